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
(:attr:`~seqreward.rewards.methods.RewardMethod.release`); two variants are options:
``orca`` with ``monotone=True`` (the running maximum in the last column too, a reward that never
decreases) and ``temporal-ot`` with ``band="time", transform="exp", max_iter=2000, context=1``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from seqreward._validation import as_cost_batch
from seqreward.distance import context_cost
from seqreward.rewards.methods import RewardMethod, resolve_options
from seqreward.rewards.shaping import gate_bonus, positive_transform, progress_bonus

__all__ = ["coupling", "sequence_reward"]


def _prepare(
    cost: np.ndarray, method: str, options: dict[str, Any]
) -> tuple[RewardMethod, dict[str, Any], np.ndarray, np.dtype, bool]:
    """Validate once for both public entry points.

    Returns ``(spec, resolved options, cost as float64 (B, T, M), input dtype, was_single)``.
    """
    spec, opts = resolve_options(method, options)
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
        method: a name in :data:`seqreward.METHODS`.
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
            ``"temporal-ot"``, ``"orca"``, ``"nearest"`` (:data:`seqreward.METHODS`).
        **options:
            transform: ``"exp"`` (default), ``"linear"`` or ``"none"`` (the coupling-weighted
            negative cost; TemporalOT's default); tau: exp temperature (1);
            max_cost: the linear transform's scale (required for ``"linear"``);
            context: frames each cost is averaged over (1; TemporalOT 3), see
            :func:`seqreward.distance.context_cost`;
            cost_scale: the demo's cost scale (:func:`seqreward.distance.demo_cost_scale`),
            which ``"auto"`` temperatures (``gamma``, ``tau``, ``eps``) multiply by
            :data:`~seqreward.rewards.methods.AUTO_FACTORS`;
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
            (:func:`seqreward.rewards.gate_bonus`; False, the paper) (``dtw+``, ``sdtw+``).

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
