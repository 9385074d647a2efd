"""Score matrices: the (runs, tasks) array of one score per method that rliable's aggregate
statistics (IQM, probability of improvement) take."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Protocol

import numpy as np


class ScoredRun(Protocol):
    """What :func:`score_matrices` reads of a run: its method (``reward``), task, seed and
    scores (a :class:`~seqreward.experiments.report.records.RunRecord` is one)."""

    @property
    def reward(self) -> str: ...

    @property
    def task(self) -> str: ...

    @property
    def seed(self) -> int: ...

    @property
    def scores(self) -> Mapping[str, float]: ...


def score_matrices(
    records: Sequence[ScoredRun],
    methods: Sequence[str],
    score: str = "final_success",
    tasks: Sequence[str] | None = None,
) -> tuple[dict[str, np.ndarray], list[str], str]:
    """(runs, tasks) matrices of one score per method, as rliable wants them.

    Only tasks every method has a run on are kept, and per method the first ``k`` seeds of
    each task, ``k`` its smallest seed count over those tasks (a matrix needs equal columns).

    Args:
        records: the runs; a run's method is its ``reward``.
        methods: the methods to build a matrix for, in the order of the returned dict.
        score: the key of each run's ``scores`` to read.
        tasks: the tasks to consider, in column order (default: every task of ``records``,
            sorted); runs of other tasks are ignored.

    Returns:
        ``(matrices, tasks, note)``: ``{method: (k_method, n_tasks)}``, the tasks kept, and a
        sentence on what was left out ("" when nothing was).
    """
    by_key: dict[tuple[str, str], list[ScoredRun]] = {}
    for r in records:
        by_key.setdefault((r.reward, r.task), []).append(r)
    all_tasks = sorted({r.task for r in records}) if tasks is None else list(tasks)
    kept = [t for t in all_tasks if all((m, t) in by_key for m in methods)]
    notes = []
    if len(kept) < len(all_tasks):
        left_out = ", ".join(sorted(set(all_tasks) - set(kept)))
        notes.append(f"tasks without a run of every method left out: {left_out}")
    matrices = {}
    for m in methods:
        if not kept:
            continue
        k = min(len(by_key[(m, t)]) for t in kept)
        counts = {len(by_key[(m, t)]) for t in kept}
        if len(counts) > 1:
            notes.append(f"{m}: {k} seeds per task used (some tasks have more)")
        columns = [
            [r.scores[score] for r in sorted(by_key[(m, t)], key=lambda r: r.seed)[:k]]
            for t in kept
        ]
        matrices[m] = np.array(columns, dtype=float).T
    return matrices, kept, "; ".join(notes)
