"""A run's budget, step by step: when it evaluates, what a budget that is not a whole number of
rollouts trains, the summary scores of its evaluations, and the callback that keeps SB3's
schedules on the whole budget while ``learn`` is called in chunks."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any


def evaluation_schedule(steps: int, eval_every: int, late_evals: int = 0) -> list[int]:
    """The env steps after which a run evaluates (each at the next rollout boundary): every
    ``eval_every``, ``late_evals`` more spread evenly over the last ``eval_every``, and the end."""
    regular = range(eval_every, steps + 1, eval_every)
    span = min(eval_every, steps)
    late = (steps - span * j // (late_evals + 1) for j in range(1, late_evals + 1))
    return sorted({*regular, *(s for s in late if s > 0), steps})


def rounding_note(config: Any) -> str | None:
    """What a run of ``config`` trains when its ``steps`` is not a whole number of rollouts
    (``learn`` collects whole rollouts), or None when it is."""
    rollout = config.rollout_steps
    rounded = -(-config.steps // rollout) * rollout
    if rounded == config.steps:
        return None
    near = " and ".join(str(b) for b in (rounded - rollout, rounded) if b > 0)
    return (
        f"steps={config.steps} is not a whole number of rollouts ({rollout} env steps each, "
        f"every env's episode); the run trains {rounded} steps (whole-rollout budgets near "
        f"it: {near})."
    )


def score_summary(
    rows: Sequence[dict[str, Any]], scores: Sequence[str], lower_is_better: Sequence[str] = ()
) -> dict[str, float]:
    """``final_<s>``, ``best_<s>`` and ``last3_<s>`` (the mean of the last three evaluations) of
    each score column ``s`` of a run's metrics rows; a column with no value is left out. The
    best of a column in ``lower_is_better`` (a final distance) is its minimum."""
    from seqreward.evaluation.ordered import LAST_EVALUATIONS, tail_mean

    summary = {}
    for name in scores:
        values = [float(r[name]) for r in rows if r.get(name, "") != ""]
        if values:
            summary[f"final_{name}"] = values[-1]
            summary[f"best_{name}"] = min(values) if name in lower_is_better else max(values)
            summary[f"last{LAST_EVALUATIONS}_{name}"] = tail_mean(values)
    return summary


def pinned_budget(total: int) -> Any:
    """An SB3 callback that makes the model's schedules (learning rate, DQN's exploration)
    run over the whole budget ``total`` although ``learn`` is called in chunks."""
    from stable_baselines3.common.callbacks import BaseCallback

    class PinnedBudget(BaseCallback):
        def _on_training_start(self) -> None:
            self.model._total_timesteps = total

        def _on_step(self) -> bool:
            return True

    return PinnedBudget()
