r"""Per-step sequence-matching rewards: cost matrix + coupling -> reward for every learner step.

Every method follows the same three stages (ORCA skips the first two, see below), after an
optional **context** cost (``context=k``: each cost is averaged over k forward-shifted frames of
both sequences, :func:`seqreward.distance.context_cost`; TemporalOT's release uses 3):

1. **Coupling.** The method's alignment or transport plan ``A`` (T, M), each row normalised to sum
   to 1: ``Abar[t] = A[t] / A[t].sum()``.
2. **Matching reward.** ``raw[t] = -sum_j cost[t, j] * Abar[t, j]``, made non-negative by the
   ``transform``: ``"exp"`` gives ``exp(raw / tau)``, ``"linear"`` gives ``(max_cost + raw) /
   max_cost``. ``"none"`` skips the normalisation and the transform: the reward is the
   coupling-weighted negative cost ``-sum_j cost[t, j] * A[t, j]`` (TemporalOT's release, whose
   plan rows sum to 1/T).
3. **Progress bonus** ("+" methods, the paper's Algorithm 1). Step ``i >= 1`` *makes progress* when
   ``argmax_j A[i, j]`` is later than every demo frame matched before (``bonus="forward"``, the
   paper) or differs from step ``i-1``'s (``bonus="any-change"``, the authors' release). The bonus
   ``B[t]`` adds up ``r[i-1]`` over the progress steps ``i <= t``, and the reward is
   ``r[t] + B[t]`` (divided by M with ``bonus_normalize=True``, the release's humanoid setting).
   With ``bonus_gate=True`` (not in the paper) the bonus is scaled by ``r[t] / max_{s <= t} r[s]``:
   it pays in full while the current match is as good as the best one so far and fades as the
   match worsens, so a learner that leaves the demonstration's poses (falls, say) stops
   collecting what it earned before.

``nearest`` matches each learner frame to its nearest demo frame, with no alignment at all
(its coupling is the row-wise argmin of the cost): the baseline every alignment is measured
against.

ORCA's reward is the last column ``covered[t, M-1]`` of the ordered coverage of the per-cell
similarities ``transform(-cost)`` (already in [0, 1]).

``temporal-ot`` and ``orca`` follow their authors' public releases by default
(:attr:`RewardMethod.release`); two variants are options:
``orca`` with ``monotone=True`` (the running maximum in the last column too, a reward that never
decreases) and ``temporal-ot`` with ``band="time", transform="exp", max_iter=2000, context=1``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from numbers import Real
from typing import Any

import numpy as np

from seqreward._validation import (
    as_cost_batch,
    check_choice,
    check_non_negative,
    check_positive,
)
from seqreward.distance import context_cost
from seqreward.matching import (
    diagonal_band,
    open_end_soft_dtw,
    ordered_coverage,
    ot_plan,
    soft_dtw,
    temporal_ot_mask,
)

__all__ = [
    "METHODS",
    "RewardMethod",
    "coupling",
    "gate_bonus",
    "positive_transform",
    "progress_bonus",
    "sequence_reward",
    "temperature_name",
]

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
        method's own defaults over them), then its own. What :func:`sequence_reward` checks."""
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


def _resolve_auto(method: str, options: dict[str, Any]) -> None:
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


def _resolve(method: str, options: dict[str, Any]) -> tuple[RewardMethod, dict[str, Any]]:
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
    _resolve_auto(method, resolved)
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


def positive_transform(
    raw: np.ndarray, transform: str = "exp", tau: float = 1.0, max_cost: float | None = None
) -> np.ndarray:
    """Map non-positive matching rewards (negated costs) to non-negative rewards.

    Args:
        raw: array of any shape, typically ``-cost`` averaged under a coupling.
        transform: ``"exp"`` -> ``exp(raw / tau)``; ``"linear"`` -> ``(max_cost + raw) / max_cost``;
            ``"none"`` -> ``raw`` unchanged.

    Returns:
        Array of the shape of ``raw``; in (0, 1] for raw <= 0 (linear: when ``-raw <= max_cost``).
    """
    if transform == "exp":
        return np.exp(raw / tau)
    if transform == "none":
        return raw
    return (max_cost + raw) / max_cost


def progress_bonus(step_rewards: np.ndarray, alignment: np.ndarray, mode: str) -> np.ndarray:
    """The cumulative progress bonus of the paper's Algorithm 1.

    Args:
        step_rewards: (B, T) non-negative matching rewards r.
        alignment: (B, T, M) coupling whose row-wise argmax is the demo frame each step matches.
        mode: ``"forward"`` (progress = a strictly later demo frame than any matched so far) or
            ``"any-change"`` (progress = a different frame than the previous step's).

    Returns:
        (B, T) bonus ``B[t] = sum_{1 <= i <= t, progress at i} r[i-1]``; ``B[0] = 0``.
    """
    matched = np.argmax(alignment, axis=-1)  # (B, T)
    progress = np.zeros(matched.shape, dtype=bool)
    if mode == "forward":
        best_so_far = matched.copy()
        best_so_far[:, 0] = 0  # step 0 is matched to demo frame 0 by the alignment's constraint
        best_so_far = np.maximum.accumulate(best_so_far, axis=1)
        progress[:, 1:] = matched[:, 1:] > best_so_far[:, :-1]
    else:
        progress[:, 1:] = matched[:, 1:] != matched[:, :-1]
    gains = np.zeros_like(step_rewards)
    gains[:, 1:] = np.where(progress[:, 1:], step_rewards[:, :-1], 0.0)
    return np.cumsum(gains, axis=1)


def gate_bonus(bonus: np.ndarray, step_rewards: np.ndarray) -> np.ndarray:
    """Scale the progress bonus by how much of its best match each step still holds.

    Args:
        bonus: (B, T) progress bonus (:func:`progress_bonus`).
        step_rewards: (B, T) non-negative matching rewards r.

    Returns:
        (B, T) ``bonus[t] * r[t] / max_{s <= t} r[s]`` (0 where no step so far has a reward).
    """
    best = np.maximum.accumulate(step_rewards, axis=1)
    held = np.divide(step_rewards, best, out=np.zeros_like(step_rewards), where=best > 0)
    return bonus * held


def _prepare(cost: np.ndarray, method: str, options: dict[str, Any]):
    """Validate once for both public entry points.

    Returns ``(spec, resolved options, cost as float64 (B, T, M), input dtype, was_single)``.
    """
    spec, opts = _resolve(method, options)
    batch, single = as_cost_batch(cost)
    if opts["transform"] == "linear" and batch.max() > opts["max_cost"]:
        raise ValueError(
            f"cost reaches {float(batch.max()):g} but max_cost={opts['max_cost']:g}: the linear "
            "transform would give negative rewards; pass max_cost >= the largest cost."
        )
    cost64 = context_cost(batch.astype(np.float64, copy=False), opts["context"])
    return spec, opts, cost64, batch.dtype, single


def coupling(cost: np.ndarray, method: str, **options: Any) -> np.ndarray:
    """The coupling or alignment a method matches with, before row normalisation.

    Args:
        cost: (T, M) or (B, T, M) costs.
        method: a name in :data:`METHODS`.
        **options: the method's options (see :func:`sequence_reward`).

    Returns:
        Array of the shape of ``cost`` (float64): the transport plan (``ot``, ``temporal-ot``),
        the (expected) alignment (``dtw``, ``sdtw`` and their "+" variants), the ordered
        coverage table (``orca``) or the nearest-frame matching (``nearest``: each row puts
        its weight on the row's minimum cost, ties split evenly), of the context cost when
        ``context > 1``.
    """
    spec, opts, cost64, _, single = _prepare(cost, method, options)
    result = spec.coupling(cost64, opts)
    return result[0] if single else result


def sequence_reward(cost: np.ndarray, method: str, **options: Any) -> np.ndarray:
    """Per-step rewards of learner episodes against one demonstration.

    Args:
        cost: (T, M) or (B, T, M) pairwise costs, float32 or float64: ``cost[t, j]`` is the
            distance between learner frame t and demonstration frame j.
        method: one of ``"ot"``, ``"dtw"``, ``"sdtw"``, ``"dtw+"``, ``"sdtw+"``,
            ``"temporal-ot"``, ``"orca"``, ``"nearest"`` (:data:`METHODS`).
        **options:
            transform: ``"exp"`` (default), ``"linear"`` or ``"none"`` (the coupling-weighted
            negative cost; TemporalOT's default); tau: exp temperature (1);
            max_cost: the linear transform's scale (required for ``"linear"``);
            context: frames each cost is averaged over (1; TemporalOT 3), see
            :func:`seqreward.distance.context_cost`;
            cost_scale: the demo's cost scale (:func:`seqreward.distance.demo_cost_scale`),
            which ``"auto"`` temperatures (``gamma``, ``tau``, ``eps``) multiply by
            :data:`AUTO_FACTORS`;
            gamma: soft-DTW temperature (``sdtw``, ``sdtw+``; 5);
            open_end (DTW methods): align with a prefix of the demonstration, the path ending
            at any demo frame (False), :func:`seqreward.matching.open_end_soft_dtw`; for
            episodes a time limit cut short;
            reg: OT entropic regularisation (``ot``; 0 = exact EMD);
            width, eps, max_iter, band (``temporal-ot``): band half-width (10), entropic
            regularisation (0.01), Sinkhorn iterations (100), and ``"release"`` (width in demo
            frames around an even diagonal, :func:`seqreward.matching.temporal_ot_mask`) or
            ``"time"`` (width in frames of the longer sequence around the time-normalised
            diagonal, :func:`seqreward.matching.diagonal_band`);
            monotone (``orca``): running maximum in the last coverage column too (False);
            bonus: ``"forward"`` (default) or ``"any-change"``; bonus_normalize: divide the "+"
            reward by M; bonus_gate: scale the bonus by ``r[t] / max_{s <= t} r[s]``
            (:func:`gate_bonus`; False, the paper) (``dtw+``, ``sdtw+``).

    Returns:
        (T,) or (B, T) rewards in the dtype of ``cost``.

    Example:
        >>> import numpy as np
        >>> cost = np.abs(np.arange(4.0)[:, None] - np.array([1.0, 3.0])[None, :])
        >>> sequence_reward(cost, "dtw", transform="linear", max_cost=3).round(3).tolist()
        [0.667, 1.0, 0.667, 1.0]
    """
    spec, opts, cost64, dtype, single = _prepare(cost, method, options)
    plan = spec.coupling(cost64, opts)
    if spec.name == "orca":
        rewards = plan[:, :, -1]
    elif opts["transform"] == "none":
        rewards = -np.einsum("btm,btm->bt", cost64, plan)
    else:
        weights = plan / plan.sum(axis=-1, keepdims=True)
        raw = -np.einsum("btm,btm->bt", cost64, weights)
        rewards = positive_transform(raw, opts["transform"], opts["tau"], opts["max_cost"])
        if spec.progress_bonus:
            bonus = progress_bonus(rewards, plan, opts["bonus"])
            if opts["bonus_gate"]:
                bonus = gate_bonus(bonus, rewards)
            rewards = rewards + bonus
            if opts["bonus_normalize"]:
                rewards = rewards / cost64.shape[-1]
    rewards = rewards.astype(dtype, copy=False)
    return rewards[0] if single else rewards
