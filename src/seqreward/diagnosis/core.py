"""Which reward, at which temperature, for this demonstration? Answered before any training.

A sequence reward trains a policy only if its optimum is the task: the episode that does the
task must be paid more than the episodes a learner produces on its way there. ``diagnose``
scores labelled reference episodes (:class:`~seqreward.diagnosis.references.Reference`: from
the demonstration alone, or from an env's policies) with every method x temperature and reads
off, per reward:

* the true reference's **rank** among the true and failing references (by discounted return)
  and its **margin** over the best failing one, as a share of their spread (+1: the true one
  first by the whole spread, < 0: something failing is paid more);
* **flags**, each a way a reward is known to go wrong:

  - ``pays-stopping``: an episode that stops part of the way and holds is paid more than the
    true one (the learner's optimum is to stop);
  - ``order-blind``: the reversed episode's undiscounted return is within
    :data:`ORDER_BLIND_SHARE` of the spread of the true one's (the paper's Prop. 2: OT cannot
    tell the order);
  - ``pays-stalling``: an episode that stalls on a frame ties or beats the true one (Prop. 3:
    DTW pays stalling);
  - ``vanishing-return``: the true episode's, or every partly-done episode's, return is below
    the releases' first-episode scaling guard (1e-5): the reward is effectively zero short of
    near-perfect imitation, and no scaling lifts it into a range a learner can follow (ORCA's
    coverage product over many frames at a low temperature);
  - ``pays-only-exact``: the near-demo references (the true episode with noise of half a demo
    step and of one, and offset by half a step:
    :func:`~seqreward.diagnosis.references.near_demo_references`) are paid, on average, less
    than :data:`NEAR_SHARE` of the way from the worst failing reference to the true one (their
    ``near_share``): a learner a step off the demo is paid like one that fails, and has nothing
    to climb (a temperature too sharp for anything but an exact replay).

The **recommendation** is the reward with the true reference first and no flag, by the widest
margin; rewards within :data:`MARGIN_TIE` of that margin are tied, and the tie goes to the one
that pays the near-demo references most (so the sharpest temperature, whose margin over exact
edits of the demo is always widest, is not preferred for it). Temperatures are multiples of
the demo's own cost scale (:func:`seqreward.distance.demo_cost_scale`), so the same factors
mean the same thing for costs in cells, metres or feature units.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from seqreward.diagnosis.references import (
    Reference,
    demo_references,
    demo_step,
    near_demo_references,
)
from seqreward.distance import demo_cost_scale
from seqreward.rewards import METHODS, sequence_reward
from seqreward.rewards.methods import AUTO_FACTORS, temperature_name

__all__ = [
    "FACTORS",
    "FLAGS",
    "MARGIN_TIE",
    "NEAR_SHARE",
    "ORDER_BLIND_SHARE",
    "Diagnosis",
    "EnvDiagnosis",
    "RewardVariant",
    "diagnose",
    "temperature_grid",
]

Distance = Callable[[np.ndarray, np.ndarray], np.ndarray]

#: Temperatures swept, as multiples of the demo's cost scale.
FACTORS = (0.1, 0.3, 1.0, 3.0, 10.0)
FLAGS = ("pays-stopping", "order-blind", "pays-stalling", "vanishing-return", "pays-only-exact")
ORDER_BLIND_SHARE = 0.05
NEAR_SHARE = 0.1  # pays-only-exact: near-demo episodes paid below this share of the way up
MARGIN_TIE = 0.05  # margins this close are tied; the tie goes to the larger near_share
VANISHING = 1e-5  # the releases' guard in 10 / (|first episode's return| + 1e-5)


@dataclass(frozen=True)
class RewardVariant:
    """One reward to diagnose: a method and its ``sequence_reward`` options.

    Attributes:
        method: a :data:`seqreward.METHODS` name.
        options: its options (the temperature among them).
        factor: the temperature as a multiple of the demo's cost scale (None: given absolutely).
    """

    method: str
    options: Mapping[str, Any] = field(default_factory=dict)
    factor: float | None = None

    @property
    def temperature(self) -> str:
        """``name=value`` of the method's temperature, or ``"default"``."""
        name = temperature_name(self.method)
        value = self.options.get(name)
        return f"{name}={value:.3g}" if isinstance(value, float | int) else "default"

    @property
    def label(self) -> str:
        return f"{self.method} ({self.temperature})"

    @property
    def described_options(self) -> str:
        """Every option of the variant, ``name=value`` joined by ``, `` (numbers to 3 digits)."""
        shown = (
            f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}"
            for k, v in sorted(self.options.items())
        )
        return ", ".join(shown)


def temperature_grid(
    methods: Iterable[str],
    cost_scale: float,
    factors: Sequence[float] = FACTORS,
    options: Mapping[str, Mapping[str, Any]] | None = None,
) -> list[RewardVariant]:
    """Every method at every factor x ``cost_scale`` of its temperature
    (:func:`seqreward.rewards.methods.temperature_name`: ``gamma`` for soft-DTW, ``eps`` for
    TemporalOT, the exp transform's ``tau`` otherwise; soft-DTW's ``tau`` at its auto value).

    Args:
        options: per method, options applied to all of its variants (e.g. a transform).
    """
    if not cost_scale > 0:
        raise ValueError(f"cost_scale must be > 0, got {cost_scale!r}.")
    variants = []
    for method in methods:
        if method not in METHODS:
            raise ValueError(f"unknown method {method!r}; valid methods are {', '.join(METHODS)}.")
        name = temperature_name(method)
        base = dict((options or {}).get(method, {}))
        if name != "tau":
            base.setdefault("tau", AUTO_FACTORS["tau"] * cost_scale)
        for factor in factors:
            chosen = {**base, name: float(factor) * cost_scale}
            variants.append(RewardVariant(method, chosen, float(factor)))
    return variants


@dataclass
class EnvDiagnosis:
    """What an env hands the diagnosis (its :class:`~seqreward.registry.EnvSpec`'s
    ``diagnosis`` hook).

    Attributes:
        demo: (M, ...) demonstration frames in the distance's space.
        distance: the env's distance.
        references: the env's labelled episodes (one ``true``).
        options: per method, the options of the env's reward besides the temperature (its
            transform, context, ...), applied to every grid variant.
        variants: the env's configured rewards (e.g. the temperatures its runs train with),
            diagnosed beside the grid.
    """

    demo: np.ndarray
    distance: Distance
    references: list[Reference]
    options: dict[str, dict[str, Any]]
    variants: list[RewardVariant]


def diagnose_env_setup(
    setup: EnvDiagnosis,
    methods: Sequence[str] | None = None,
    factors: Sequence[float] = FACTORS,
    discount: float = 0.99,
    progress: bool = False,
) -> Diagnosis:
    """An env's references (its ``diagnosis`` hook's :class:`EnvDiagnosis`) scored by its own
    configured rewards, then every method of ``methods`` (default: all) at ``factors`` x the
    demo's cost scale with the env's options."""
    methods = list(methods or METHODS)
    scale = demo_cost_scale(setup.demo, setup.distance)
    variants = [v for v in setup.variants if v.method in methods]
    variants += temperature_grid(methods, scale, factors, setup.options)
    return diagnose(
        setup.demo,
        setup.distance,
        setup.references,
        variants=variants,
        discount=discount,
        progress=progress,
    )


def recommended_variant(diagnosis: Diagnosis) -> RewardVariant | None:
    """The :class:`RewardVariant` of the diagnosis's recommendation (None: none)."""
    best = diagnosis.recommendation
    if best is None:
        return None
    return diagnosis.variants[diagnosis.summary.index(best)]


def config_rewards(
    config: Any, reward_fn: Callable[[Any], Any]
) -> tuple[dict[str, dict[str, Any]], list[RewardVariant]]:
    """Per method, the options a run of ``config`` with that method rewards with (``reward_fn``:
    config -> its :class:`~seqreward.integration.SequenceReward`; the config's own
    ``reward_options`` only for its own reward), and one variant each: an env hook's
    ``options`` and ``variants``."""
    import dataclasses

    options = {}
    for method in METHODS:
        settings = dataclasses.replace(config, reward=method, reward_options={})
        options[method] = dict(reward_fn(settings).options)
    options[config.reward] = dict(reward_fn(config).options)
    return options, [RewardVariant(m, options[m]) for m in METHODS]


STILL_FRACTION = 0.05  # a demo step below this share of a typical moving step barely moves


def _roughness(rows: np.ndarray, most: int = 2000) -> float:
    """(N, K) rows: the median distance between consecutive rows over the median distance
    between two rows (about 1 for unordered rows, well below 1 along a trajectory); the
    spread from at most ``most`` pairs (a fixed draw), 200 at a time (12k-d rows fit)."""
    gaps = np.linalg.norm(np.diff(rows, axis=0), axis=1)
    n = len(rows)
    if n * (n - 1) // 2 <= most:
        i, j = np.triu_indices(n, k=1)
    else:
        draw = np.random.default_rng(0).integers(0, n, size=(2, 2 * most))
        i, j = draw[:, draw[0] != draw[1]][:, :most]
    chunks = range(0, len(i), 200)
    pairs = [np.linalg.norm(rows[i[k : k + 200]] - rows[j[k : k + 200]], axis=1) for k in chunks]
    spread = float(np.median(np.concatenate(pairs)))
    return float(np.median(gaps)) / spread if spread > 0 else 1.0


def demo_warnings(demo: np.ndarray, distance: Distance) -> list[str]:
    """What about ``demo`` (M, ...) makes the diagnosis's temperatures suspect, one line each:
    a (D, M) array passed transposed (fewer frames than values per frame, and smoother along
    its columns than along its rows: a 50-frame demo of 512-d embeddings is not warned about),
    and a demo that holds (nearly) still for most of its steps, whose median step cost, the
    cost scale every temperature is a multiple of, is then set by the still steps."""
    demo = np.asarray(demo)
    found = []
    values = int(np.prod(demo.shape[1:]))
    flat = demo.astype(np.float64)
    if (
        demo.ndim == 2
        and 3 <= len(demo) < values
        and _roughness(flat.T) < _roughness(flat)  # its columns are the trajectory
    ):
        found.append(
            f"the demo has {len(demo)} frames of {values} values each, fewer frames than values: "
            f"if it is a transposed (D, M) array, pass demo.T ({values} frames of {len(demo)})."
        )
    steps = np.diagonal(np.asarray(distance(demo[None], demo), dtype=np.float64)[0], offset=1)
    moving = steps[steps > 0]
    if moving.size >= 2:
        typical = float(np.percentile(moving, 90))  # a step of the demo's moving part
        still = int(np.sum(steps < STILL_FRACTION * typical))
        scale = float(np.median(moving))
        if still > len(steps) / 2 and scale < STILL_FRACTION * typical:
            found.append(
                f"the demo holds (nearly) still for {still} of its {len(steps)} steps: its cost "
                f"scale {scale:.3g} is {typical / scale:.0f}x below a moving step's "
                f"{typical:.3g}, so temperatures scaled to it are that much sharper; trim the "
                "still frames or give the temperatures explicitly."
            )
    return found


@dataclass
class Diagnosis:
    """What :func:`diagnose` found.

    Attributes:
        rows: one per variant x reference: ``method``, ``temperature``, ``factor``,
            ``options``, ``reference``, ``role``, ``return`` (mean discounted),
            ``undiscounted``, ``rank`` (among true and failing references; empty for neutral
            ones), ``flags`` (the variant's, ``;``-separated).
        summary: one per variant: ``method``, ``temperature``, ``factor``, ``options`` (every
            option, ``name=value, ...``), ``true_return``, ``rank``, ``ranked`` (how many
            references were ranked), ``best_other``, ``margin``, ``near_share`` (the near-demo
            references' share of the way from the worst failure to the true one; empty
            without them), ``flags``, ``recommended``.
        recommendation: the recommended summary row, or None when no variant ranks the true
            reference first without a flag.
        cost_scale: the demo's cost scale the factors multiply.
        warnings: what about the demo makes the temperatures suspect
            (:func:`demo_warnings`), one line each.
        variants: the rewards scored, one per ``summary`` row, in its order.
    """

    rows: list[dict[str, Any]]
    summary: list[dict[str, Any]]
    recommendation: dict[str, Any] | None
    cost_scale: float
    warnings: list[str] = field(default_factory=list)
    variants: list[RewardVariant] = field(default_factory=list)


def _returns(rewards: np.ndarray, discount: float) -> tuple[np.ndarray, np.ndarray]:
    """(S, T) rewards -> mean discounted and mean undiscounted return over the S episodes."""
    weights = discount ** np.arange(rewards.shape[1])
    return rewards @ weights, rewards.sum(axis=1)


def near_share(refs: Sequence[Reference], returns: np.ndarray, true: int) -> float | None:
    """The near-demo references' mean return as a share of the way from the worst ranked
    failing reference (0) to the true one (1); None without near-demo references, or when no
    failing reference is paid less than the true one."""
    near = [i for i, r in enumerate(refs) if r.kind == "near"]
    failing = [i for i, r in enumerate(refs) if r.role == "fails"]
    if not near or not failing:
        return None
    floor = min(returns[i] for i in failing)
    if not returns[true] > floor:
        return None
    return float((np.mean(returns[near]) - floor) / (returns[true] - floor))


def _flags(
    refs: Sequence[Reference], returns: np.ndarray, totals: np.ndarray, true: int
) -> list[str]:
    ranked = [i for i, r in enumerate(refs) if r.role in ("true", "fails")]
    spread = float(np.ptp(totals[ranked])) if len(ranked) > 1 else 0.0
    tol = 1e-6 * max(1.0, abs(float(returns[true])))  # ties up to rounding
    by_kind = {k: [i for i, r in enumerate(refs) if r.kind == k] for k in ("stops", "reversed")}
    stalls = [i for i, r in enumerate(refs) if r.kind == "stalls"]
    flags = []
    if any(returns[i] > returns[true] + tol for i in by_kind["stops"]):
        flags.append("pays-stopping")
    if any(
        abs(totals[i] - totals[true]) <= ORDER_BLIND_SHARE * spread for i in by_kind["reversed"]
    ):
        flags.append("order-blind")
    if any(returns[i] >= returns[true] - tol for i in stalls):
        flags.append("pays-stalling")
    partial = [abs(totals[i]) for i in by_kind["stops"]]
    if abs(totals[true]) < VANISHING or (partial and max(partial) < VANISHING):
        flags.append("vanishing-return")
    share = near_share(refs, returns, true)
    if share is not None and share < NEAR_SHARE:
        flags.append("pays-only-exact")
    return flags


def _recommend(summary: Sequence[dict[str, Any]]) -> dict[str, Any] | None:
    """The unflagged reward with the true reference first by the widest margin, a tie (within
    :data:`MARGIN_TIE`) going to the one that pays the near-demo references most."""
    fine = [s for s in summary if s["rank"] == 1 and not s["flags"]]
    if not fine:
        return None
    widest = max(s["margin"] for s in fine)
    tied = [s for s in fine if s["margin"] >= widest - MARGIN_TIE]
    return max(tied, key=lambda s: (s["near_share"] or 0.0, s["margin"]))


def diagnose(
    demo: np.ndarray,
    distance: Distance,
    references: Sequence[Reference] | None = None,
    *,
    episode_length: int | None = None,
    methods: Sequence[str] | None = None,
    factors: Sequence[float] = FACTORS,
    variants: Sequence[RewardVariant] | None = None,
    options: Mapping[str, Mapping[str, Any]] | None = None,
    discount: float = 0.99,
    seed: int = 0,
    progress: bool = False,
    near: bool = True,
) -> Diagnosis:
    """Score reference episodes with every reward and recommend one.

    Args:
        demo: (M, ...) demonstration frames, in the space ``distance`` compares.
        distance: ``(learner (B, T, ...), demo (M, ...)) -> cost (B, T, M)``.
        references: labelled episodes (exactly one with role ``"true"``); default: the
            demo-only references of :func:`~seqreward.diagnosis.references.demo_references`
            at ``episode_length``.
        episode_length: the learner's episode length T (needed without ``references``).
        methods: methods of the default temperature grid (default: every method).
        factors: temperatures of the grid, multiples of the demo's cost scale.
        variants: explicit rewards to diagnose instead of the grid (e.g. a trained run's).
        options: per-method options of every grid variant (e.g. ``{"ot": {"transform":
            "linear", "max_cost": 6}}``).
        discount: the learner's discount of the returns.
        seed: draws the misaligned reference and the near-demo references' noise.
        near: add the near-demo references (float frames only) to ``references``.

    Returns:
        A :class:`Diagnosis`.
    """
    from tqdm import tqdm

    demo = np.asarray(demo)
    if not 0.0 < discount <= 1.0:
        raise ValueError(f"discount must be in (0, 1], got {discount!r}.")
    if references is None:
        if episode_length is None:
            raise ValueError(
                "give references or episode_length (the learner's steps per episode), so the "
                "demo can be replayed at the learner's length."
            )
        references = demo_references(demo, episode_length, seed=seed)
    refs = list(references)
    trues = [i for i, r in enumerate(refs) if r.role == "true"]
    if len(trues) != 1:
        raise ValueError(
            f"references must hold exactly one with role 'true' (the episode that does the "
            f"task), got {len(trues)}: {[refs[i].name for i in trues]}."
        )
    for ref in refs:  # (S, T, ...) episodes of the demo's frames
        shape = np.shape(ref.frames)
        if len(shape) != demo.ndim + 1 or shape[2:] != demo.shape[1:]:
            raise ValueError(
                f"reference {ref.name!r}: frames of shape {shape} are not (S, T, "
                f"{', '.join(map(str, demo.shape[1:]))}) episodes of the demo's "
                f"{demo.shape[1:]} frames; one episode of (T, ...) frames is frames[None]."
            )
    true = trues[0]
    if near and not any(r.kind == "near" for r in refs):
        refs += near_demo_references(refs[true], demo_step(demo), seed)
    costs = [np.asarray(distance(np.asarray(r.frames), demo), dtype=np.float64) for r in refs]
    for ref, cost in zip(refs, costs, strict=True):
        want = (len(ref.frames), np.shape(ref.frames)[1], len(demo))
        if cost.shape != want:
            raise ValueError(
                f"distance returned shape {cost.shape} for reference {ref.name!r}; a distance "
                f"maps (S, T, ...) episodes and (M, ...) demo frames to (S, T, M) costs, {want}."
            )
    scale = demo_cost_scale(demo, distance)
    if variants is None:
        variants = temperature_grid(methods or list(METHODS), scale, factors, options)
    # one batched call per reward for all references of the same length (they usually are)
    lengths = {c.shape[1] for c in costs}
    batches = {t: [i for i, c in enumerate(costs) if c.shape[1] == t] for t in lengths}
    stacked = {t: np.concatenate([costs[i] for i in members]) for t, members in batches.items()}
    rows: list[dict[str, Any]] = []
    summary: list[dict[str, Any]] = []
    for variant in tqdm(variants, desc="rewards", disable=not progress):
        returns = np.empty(len(refs))
        totals = np.empty(len(refs))
        for t, members in batches.items():
            rewards = sequence_reward(stacked[t], variant.method, **variant.options)
            discounted, undiscounted = _returns(rewards, discount)
            start = 0
            for i in members:
                n = len(costs[i])
                returns[i] = discounted[start : start + n].mean()
                totals[i] = undiscounted[start : start + n].mean()
                start += n
        ranked = [i for i, r in enumerate(refs) if r.role in ("true", "fails")]
        order = {i: 1 + sum(returns[j] > returns[i] for j in ranked) for i in ranked}
        others = [i for i in ranked if i != true]
        best = max(others, key=lambda i: returns[i]) if others else None
        spread = float(np.ptp(returns[ranked])) if len(ranked) > 1 else 0.0
        margin = (returns[true] - returns[best]) / spread if best is not None and spread else 0.0
        flags = _flags(refs, returns, totals, true)
        common = {
            "method": variant.method,
            "temperature": variant.temperature,
            "factor": "" if variant.factor is None else variant.factor,
            "options": variant.described_options,
        }
        share = near_share(refs, returns, true)
        for i, ref in enumerate(refs):
            rows.append(
                {
                    **common,
                    "reference": ref.name,
                    "role": ref.role,
                    "return": float(returns[i]),
                    "undiscounted": float(totals[i]),
                    "rank": order.get(i, ""),
                    "flags": ";".join(flags),
                }
            )
        summary.append(
            {
                **common,
                "true_return": float(returns[true]),
                "rank": order[true],
                "ranked": len(ranked),
                "best_other": "" if best is None else refs[best].name,
                "margin": float(margin),
                "near_share": "" if share is None else share,
                "flags": ";".join(flags),
                "recommended": False,
            }
        )
    recommendation = _recommend(summary)
    if recommendation is not None:
        recommendation["recommended"] = True
    warnings = demo_warnings(demo, distance)
    return Diagnosis(rows, summary, recommendation, scale, warnings, list(variants))
