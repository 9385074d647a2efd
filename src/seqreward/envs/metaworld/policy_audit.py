"""Does a reward pay the expert most? ``seqreward audit metaworld --task T``.

Before spending a training run on a reward, score a few reference policies with it on the
learner's own episodes: Meta-World's scripted expert, the expert stopped after k agent steps
(the hand then holds still: a policy that reaches part of the way and stays), a hand that never
moves, and random actions. A reward that pays a stopped or motionless hand more than the expert
makes stopping the learner's optimum, whatever the learner; one that ranks the expert first
at least points the right way. Trained runs' final policies can join them (``--policy-runs``):
whether a reward pays another reward's learned policy more than its own tells a learner that
missed the reward's optimum from a reward whose optimum is not the task. Returns are taken
before the releases' first-episode scaling, which multiplies every return of a run by the same
positive number (ranks unchanged).

Writes ``audit.csv`` (every reward x policy: mean and std of the discounted return, the
policy's success steps, its rank), ``audit_summary.csv`` (per reward: the expert's rank and
its margin over the best other policy) and ``audit.png`` (returns scaled per reward).
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from seqreward.envs.metaworld.demos import EXPERT
from seqreward.evaluation.audit import PolicyReturnRow, rank_policies
from seqreward.io import write_csv
from seqreward.training.common import check_reward_name


def reward_variants(
    methods: Sequence[str], options: Mapping[str, Mapping[str, Sequence[Any]]]
) -> dict[str, tuple[str, dict[str, Any]]]:
    """Label -> (method, its ``sequence_reward`` options): every combination of the values
    listed for a method (``{"sdtw+": {"gamma": [5, 0.1]}}`` gives ``sdtw+ (gamma=5)`` and
    ``sdtw+ (gamma=0.1)``); a method without options is itself."""
    from seqreward.rewards import METHODS

    for method in options:
        if method not in methods:
            raise ValueError(
                f"options name {method!r}, which is not among the audited methods "
                f"{list(methods)}; add it to --methods."
            )
    variants = {}
    for method in methods:
        check_reward_name(method, list(METHODS))
        given = options.get(method, {})
        names = list(given)
        for values in itertools.product(*(given[n] for n in names)):
            chosen = dict(zip(names, values, strict=True))
            shown = ", ".join(
                f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in chosen.items()
            )
            variants[f"{method} ({shown})" if chosen else method] = (method, chosen)
    return variants


def audit_metaworld(
    config: Any,
    methods: Sequence[str],
    options: Mapping[str, Mapping[str, Sequence[Any]]] | None = None,
    seeds: Sequence[int] = (1, 2, 3),
    holds: Sequence[int] = (0, 10, 20),
    discount: float = 0.99,
    progress: bool = True,
    policy_runs: Sequence[str | Path] = (),
) -> list[PolicyReturnRow]:
    """Rank the reference policies under each reward variant on ``config``'s task and demo.

    Args:
        config: a :class:`~seqreward.envs.metaworld.run.MetaWorldConfig` (task, demonstration,
            transform and temperature; its ``reward`` is replaced by each method).
        methods: :data:`seqreward.METHODS` names.
        options: per method, option -> values to try (see :func:`reward_variants`).
        seeds: placement seeds: one episode of every policy on each.
        holds: agent steps after which the stopped experts hold still (0: never moves).
        discount: the return's discount.
        policy_runs: finished runs of the task whose final policies join the references
            (:func:`learned_policies`).
    """
    from seqreward.envs.metaworld.demos import reference_episodes
    from seqreward.envs.metaworld.run import demonstration, learned_policies, sequence_reward_fn

    variants = reward_variants(methods, options or {})
    found = reference_episodes(
        config.task, seeds, holds, learned_policies(policy_runs, config.task), progress
    )
    episodes = {name: frames for name, (frames, _) in found.items()}
    success = {name: steps for name, (_, steps) in found.items()}
    demo = demonstration(config)
    rewards = {}
    for label, (method, chosen) in variants.items():
        settings = dataclasses.replace(
            config, reward=method, reward_options=dict(chosen), first_episode_scale=None
        )
        rewards[label] = sequence_reward_fn(settings, demo)
    return rank_policies(rewards, episodes, success, discount=discount)


def summary_rows(rows: Sequence[PolicyReturnRow]) -> list[dict[str, Any]]:
    """Per reward: the expert's rank and return, the best other policy, and the expert's margin
    over it as a fraction of the spread of all the policies' returns (> 0: the expert first)."""
    out = []
    for label in dict.fromkeys(r.reward for r in rows):
        mine = [r for r in rows if r.reward == label]
        expert = next(r for r in mine if r.policy == EXPERT)
        other = next(r for r in mine if r.policy != EXPERT)
        spread = max(r.mean_return for r in mine) - min(r.mean_return for r in mine)
        margin = (expert.mean_return - other.mean_return) / spread if spread > 0 else 0.0
        out.append(
            {
                "reward": label,
                "expert rank": f"{expert.rank} of {len(mine)}",
                "expert return": f"{expert.mean_return:.3g}",
                "best other policy": other.policy,
                "its return": f"{other.mean_return:.3g}",
                "expert margin": f"{margin:+.2f}",
            }
        )
    return out


def scaled_returns(returns: Mapping[str, float]) -> dict[str, float]:
    """Policy -> its mean return under one reward scaled to that reward's range over the
    policies (1: the best paid, 0: the worst; all 1 when every policy is paid the same)."""
    low, high = min(returns.values()), max(returns.values())
    return {p: (v - low) / (high - low) if high > low else 1.0 for p, v in returns.items()}


def write_audit(rows: Sequence[PolicyReturnRow], out: str | Path, title: str = "") -> list[Path]:
    """``audit.csv``, ``audit_summary.csv`` and ``audit.png`` in ``out``; returns their paths."""
    out = Path(out)
    table = [dataclasses.asdict(r) for r in rows]
    write_csv(out / "audit.csv", table, list(table[0]))
    summary = summary_rows(rows)
    write_csv(out / "audit_summary.csv", summary, list(summary[0]))
    return [
        out / "audit.csv",
        out / "audit_summary.csv",
        plot_audit(rows, out / "audit.png", title),
    ]


def plot_audit(rows: Sequence[PolicyReturnRow], out: str | Path, title: str = "") -> Path:
    """Rewards x policies: each reward's returns scaled to [0, 1] (its lowest to its highest
    policy), the rank written in each cell and the expert's column outlined."""
    from seqreward.diagnosis.output import rank_heatmap

    labels = list(dict.fromkeys(r.reward for r in rows))
    policies = list(dict.fromkeys(r.policy for r in rows if r.reward == labels[0]))
    policies = [EXPERT, *(p for p in policies if p != EXPERT)]
    scaled = np.zeros((len(labels), len(policies)))
    ranks = np.zeros_like(scaled, dtype=int)
    for i, label in enumerate(labels):
        mine = {r.policy: r for r in rows if r.reward == label}
        by_policy = scaled_returns({p: mine[p].mean_return for p in policies})
        scaled[i] = [by_policy[p] for p in policies]
        ranks[i] = [mine[p].rank for p in policies]
    title = title or "return per policy (scaled per reward; number: rank)"
    return rank_heatmap(scaled, ranks.tolist(), labels, policies, out, title=title)
