"""The reward methods by name and their options: :data:`METHODS` (each method's coupling, its
own options and their defaults, one line of meaning per option), the ``"auto"`` temperature
factors, and :func:`resolve_options`, which checks a method's options and fills in defaults.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from numbers import Real
from typing import Any

import numpy as np

from seqreward._validation import check_choice, check_non_negative, check_positive
from seqreward.matching import (
    diagonal_band,
    open_end_soft_dtw,
    ordered_coverage,
    ot_plan,
    soft_dtw,
    temporal_ot_mask,
)
from seqreward.rewards.shaping import positive_transform

TRANSFORMS = ("exp", "linear", "none")
BONUS_MODES = ("forward", "any-change")
BANDS = ("release", "time")


@dataclass(frozen=True)
class RewardMethod:
    """A sequence-matching reward chosen by name.

    Attributes:
        name: the id used by ``sequence_reward`` and the CLI.
        coupling: ``(cost (B, T, M) float64, options) -> (B, T, M)`` coupling or alignment;
            ``options`` holds every resolved option (common ones and ``params``).
        params: the method's own options and their defaults (they override the common defaults,
            e.g. TemporalOT's ``transform="none"``).
        progress_bonus: whether the "+" bonus is added.
        summary: one line for help texts.
        release: the public code release whose defaults the method follows (empty for the
            paper's own methods). Run configs apply their reward ``transform`` only to methods
            without one, so these keep their release's reward.
        param_docs: one line of meaning per entry of ``params`` (``seqreward methods`` lists
            them; the common and bonus options' lines are in :data:`OPTION_DOCS`).
    """

    name: str
    coupling: Callable[..., np.ndarray]
    params: dict[str, Any] = field(default_factory=dict)
    progress_bonus: bool = False
    summary: str = ""
    release: str = ""
    param_docs: dict[str, str] = field(default_factory=dict)

    @property
    def own_options(self) -> dict[str, Any]:
        """The options and defaults this method takes beyond the common ones (transform, tau,
        max_cost, context): its ``params``, and the bonus options of the "+" methods."""
        return {**(_BONUS if self.progress_bonus else {}), **self.params}

    @property
    def options(self) -> dict[str, Any]:
        """Every option the method accepts, with its default: the common ones (with this
        method's own defaults over them), then its own. What :func:`seqreward.sequence_reward`
        checks."""
        return {**_COMMON, **self.own_options}

    def option_doc(self, name: str) -> str:
        """One line on what option ``name`` does ("" when undocumented)."""
        return self.param_docs.get(name) or OPTION_DOCS.get(name, "")


def _ot(cost: np.ndarray, opts: dict[str, Any]) -> np.ndarray:
    return ot_plan(cost, reg=opts["reg"])


def _soft_dtw(cost: np.ndarray, opts: dict[str, Any]) -> np.ndarray:
    align = open_end_soft_dtw if opts["open_end"] else soft_dtw
    return align(cost, check_non_negative(opts["gamma"], "gamma"))[1]


def _dtw(cost: np.ndarray, opts: dict[str, Any]) -> np.ndarray:
    return (open_end_soft_dtw if opts["open_end"] else soft_dtw)(cost, 0.0)[1]


def _temporal_ot(cost: np.ndarray, opts: dict[str, Any]) -> np.ndarray:
    band = temporal_ot_mask if opts["band"] == "release" else diagonal_band
    mask = band(cost.shape[1], cost.shape[2], opts["width"])
    # A fixed Sinkhorn budget, as the release runs: no convergence warning.
    return ot_plan(
        cost,
        reg=check_positive(opts["eps"], "eps"),
        mask=mask,
        max_iter=opts["max_iter"],
        warn=False,
    )


def _nearest(cost: np.ndarray, opts: dict[str, Any]) -> np.ndarray:
    # No alignment: each learner frame matched to its nearest demo frame alone, exact ties
    # sharing the weight evenly, so the matching reward is transform(-min_j cost[t, j]).
    nearest = cost == cost.min(axis=-1, keepdims=True)
    return nearest / nearest.sum(axis=-1, keepdims=True)


def _orca(cost: np.ndarray, opts: dict[str, Any]) -> np.ndarray:
    similarity = positive_transform(-cost, opts["transform"], opts["tau"], opts["max_cost"])
    return ordered_coverage(similarity, monotone=opts["monotone"])


_OPEN_END = (
    "align with a prefix of the demo (the path may end at any demo frame): for episodes a time "
    "limit cut short"
)
_GAMMA = (
    "soft-DTW temperature: larger spreads the alignment over more paths (0: DTW; auto: "
    "cost_scale x AUTO_FACTORS['gamma'])"
)

METHODS: dict[str, RewardMethod] = {
    m.name: m
    for m in (
        RewardMethod(
            "ot",
            _ot,
            {"reg": 0.0},
            summary="optimal transport (exact EMD)",
            param_docs={"reg": "entropic regularisation of the plan (0: exact EMD)"},
        ),
        RewardMethod(
            "dtw",
            _dtw,
            {"open_end": False},
            summary="dynamic time warping",
            param_docs={"open_end": _OPEN_END},
        ),
        RewardMethod(
            "sdtw",
            _soft_dtw,
            {"gamma": 5.0, "open_end": False},
            summary="soft-DTW expected alignment",
            param_docs={"gamma": _GAMMA, "open_end": _OPEN_END},
        ),
        RewardMethod(
            "dtw+",
            _dtw,
            {"open_end": False},
            True,
            summary="DTW + progress bonus",
            param_docs={"open_end": _OPEN_END},
        ),
        RewardMethod(
            "sdtw+",
            _soft_dtw,
            {"gamma": 5.0, "open_end": False},
            True,
            summary="soft-DTW + progress bonus (paper)",
            param_docs={"gamma": _GAMMA, "open_end": _OPEN_END},
        ),
        RewardMethod(
            "temporal-ot",
            _temporal_ot,
            {
                "width": 10,
                "eps": 0.01,
                "max_iter": 100,
                "band": "release",
                "transform": "none",
                "context": 3,
            },
            summary="entropic OT in a band (Fu et al., NeurIPS 2024)",
            release="fuyw/TemporalOT",
            param_docs={
                "width": "half-width of the band the plan may use (demo frames for band=release)",
                "eps": "entropic regularisation of the Sinkhorn plan (auto: cost_scale x "
                "AUTO_FACTORS['eps'])",
                "max_iter": "Sinkhorn iterations (a fixed budget, no convergence test)",
                "band": "release: around an even diagonal, width in demo frames; time: around "
                "the time-normalised diagonal, width in frames of the longer sequence",
            },
        ),
        RewardMethod(
            "orca",
            _orca,
            {"monotone": False},
            summary="ordered coverage (Huey et al., ICML 2025)",
            release="portal-cornell/orca",
            param_docs={
                "monotone": "running maximum in the last coverage column too: a reward that "
                "never decreases",
            },
        ),
        RewardMethod(
            "nearest",
            _nearest,
            summary="nearest demo frame, no alignment (the baseline of arXiv 2506.06793)",
        ),
    )
}

_COMMON = {"transform": "exp", "tau": 1.0, "max_cost": None, "context": 1, "cost_scale": None}

#: ``gamma="auto"``, ``tau="auto"``, ``eps="auto"``: these multiples of the demo's cost scale
#: (:func:`seqreward.distance.demo_cost_scale`), read off the temperatures that trained on the
#: shipped envs, as multiples of their demos' scales. ORCA's coverage
#: product needs a temperature that also grows with the number of demo frames: ``tau="auto"``
#: is a start there, and the diagnosis's ``vanishing-return`` flag says when it is too low.
AUTO_FACTORS = {"gamma": 3.0, "tau": 5.0, "eps": 0.5}


def temperature_name(method: str) -> str:
    """The option that sets a method's temperature: soft-DTW's ``gamma`` (``sdtw``,
    ``sdtw+``), TemporalOT's entropic ``eps``, otherwise the exp transform's ``tau`` (ORCA's
    similarity temperature too)."""
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; valid methods are {', '.join(METHODS)}.")
    if "gamma" in METHODS[method].params:
        return "gamma"
    return "eps" if "eps" in METHODS[method].params else "tau"


def _resolve_auto(options: dict[str, Any]) -> None:
    """Replace ``"auto"`` temperatures, in place, by their factor x ``cost_scale``."""
    auto = [k for k in AUTO_FACTORS if isinstance(options.get(k), str) and options[k] == "auto"]
    if not auto:
        return
    scale = options["cost_scale"]
    if scale is None:
        raise ValueError(
            f"{auto[0]}='auto' needs cost_scale, the demo's cost between "
            "neighbouring frames: pass cost_scale=seqreward.distance.demo_cost_scale(demo, "
            "distance) (SequenceReward passes it for you)."
        )
    check_positive(scale, "cost_scale")
    for key in auto:
        options[key] = AUTO_FACTORS[key] * float(scale)


_BONUS = {"bonus": "forward", "bonus_normalize": False, "bonus_gate": False}
#: One line of meaning for each common option and each "+" bonus option.
OPTION_DOCS: dict[str, str] = {
    "transform": "exp: exp(-c / tau) of the coupling-weighted cost c; linear: (max_cost - c) "
    "/ max_cost; none: -c under the unnormalised plan (orca: of each cell's cost)",
    "tau": "temperature of the exp transform (larger: flatter rewards; auto: cost_scale x "
    "AUTO_FACTORS['tau'])",
    "cost_scale": "the demo's cost between neighbouring frames "
    "(seqreward.distance.demo_cost_scale), which auto temperatures multiply",
    "max_cost": "the linear transform's scale, the largest cost a step can have (required "
    "for transform=linear)",
    "context": "frames each cost is averaged over (forward-shifted, both sequences; 1: none)",
    "bonus": "forward: progress is a later demo frame than any matched before (the paper); "
    "any-change: a different frame than the previous step's",
    "bonus_normalize": "divide the reward with its bonus by M, the demo's frame count",
    "bonus_gate": "scale the bonus by r[t] / max r[s <= t]: it fades as the match worsens",
}


def resolve_options(method: str, options: dict[str, Any]) -> tuple[RewardMethod, dict[str, Any]]:
    """The method named ``method`` and every option it takes: ``options`` over its defaults,
    ``"auto"`` temperatures replaced, each value checked (ValueError naming the fix)."""
    spec = METHODS.get(method) if isinstance(method, str) else None
    if spec is None:
        valid = ", ".join(repr(m) for m in METHODS)
        raise ValueError(f"unknown method {method!r}; valid methods are {valid}.")
    defaults = spec.options
    unknown = sorted(set(options) - set(defaults))
    if unknown:
        raise ValueError(
            f"method {method!r} does not take option(s) {', '.join(unknown)}; "
            f"its options are {', '.join(sorted(defaults))}."
        )
    resolved = {**defaults, **options}
    _resolve_auto(resolved)
    check_choice(resolved["transform"], "transform", TRANSFORMS)
    check_positive(resolved["tau"], "tau")
    resolved["context"] = _count(resolved["context"], "context", "frames to average the cost over")
    if resolved["transform"] == "linear":
        if resolved["max_cost"] is None:
            raise ValueError(
                "transform='linear' needs max_cost, the largest cost a step can have "
                "(e.g. max_cost=6 on the 2D-navigation grid)."
            )
        check_positive(resolved["max_cost"], "max_cost")
    if resolved["transform"] == "none" and (spec.name == "orca" or spec.progress_bonus):
        need = "a similarity in [0, 1]" if spec.name == "orca" else "non-negative rewards"
        raise ValueError(
            f"method {method!r} needs {need}: pass transform='exp' or transform='linear'."
        )
    if spec.progress_bonus:
        check_choice(resolved["bonus"], "bonus", BONUS_MODES)
        for flag in ("bonus_normalize", "bonus_gate"):
            if not isinstance(resolved[flag], bool | np.bool_):
                raise ValueError(f"{flag} must be True or False, got {resolved[flag]!r}.")
    if "band" in resolved:
        check_choice(resolved["band"], "band", BANDS)
    if "max_iter" in resolved:
        resolved["max_iter"] = _count(resolved["max_iter"], "max_iter", "Sinkhorn iterations")
    return spec, resolved


def _count(value: Any, name: str, meaning: str) -> int:
    """A whole number >= 1 (integral floats, as the CLI parses them, are accepted)."""
    whole = isinstance(value, Real) and not isinstance(value, bool) and float(value).is_integer()
    if not whole or value < 1:
        raise ValueError(f"{name} must be a whole number >= 1 ({meaning}), got {value!r}.")
    return int(value)
