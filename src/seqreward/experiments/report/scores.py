"""The scores and learning curves a report analyses, and their column names and labels.

Every run has the shared scores (:data:`SCORES`) and curves (:data:`CURVES`); an env adds its
own and may name the shared ones in its own words (``EnvSpec.report.scores`` and ``.curves``),
or, naming none, gets the final and last-3 values of its run class's ``summary_scores``.
"""

from __future__ import annotations

from collections.abc import Callable

from seqreward.registry import get_env

# The scores every run has: summary.json key -> (table column, label); an env names them in its
# own words and adds its own (EnvSpec.report.scores). A run without a score has NaN there, and a
# score no run has is left out of the report.
SCORES = {
    "final_success": ("success", "success (final evaluation)"),
    "last3_success": ("success, last 3", "success (mean of the last 3 evaluations)"),
}
# metrics.csv columns every run has, drawn as learning curves: column -> y-axis label.
CURVES = {"success": "success"}


def score_table(env: str | None = None) -> dict[str, tuple[str, str]]:
    """:data:`SCORES` and the scores every registered env adds (``EnvSpec.report.scores``); an
    env's own names for the shared scores apply to that ``env`` only."""
    return _shared_and_declared(SCORES, declared_scores, env)


def declared_scores(env: str) -> dict[str, tuple[str, str]]:
    """``env``'s scores: its ``ReportSpec.scores``, or, for an env that names none, the final
    and last-3 values of each of its run class's ``summary_scores`` (besides success), marked
    where lower is better."""
    spec = get_env(env)
    if spec.report.scores:
        return dict(spec.report.scores)
    lower = set(getattr(spec.run_class, "lower_is_better", ()))
    scores = {}
    for name in getattr(spec.run_class, "summary_scores", ()):
        if name == "success":
            continue
        mark = " (lower is better)" if name in lower else ""
        scores[f"final_{name}"] = (f"{name}{mark}", f"{name} (final evaluation){mark}")
        scores[f"last3_{name}"] = (
            f"{name}, last 3{mark}",
            f"{name} (mean of the last 3 evaluations){mark}",
        )
    return scores


def lower_is_better(env: str | None) -> set[str]:
    """The summary keys of ``env``'s scores that are better when lower."""
    if env is None:
        return set()
    names = getattr(get_env(env).run_class, "lower_is_better", ())
    return {f"{prefix}_{n}" for n in names for prefix in ("final", "best", "last3")}


def curve_table(env: str | None = None) -> dict[str, str]:
    """:data:`CURVES` and the curves every registered env adds (``EnvSpec.report.curves``); an
    env's own names for the shared curves apply to that ``env`` only."""
    return _shared_and_declared(CURVES, lambda name: get_env(name).report.curves, env)


def _shared_and_declared(shared: dict, declared: Callable[[str], dict], env: str | None) -> dict:
    """``shared`` with every registered env's ``declared(name)`` entries that ``shared`` lacks,
    then ``env``'s own entries over all of them (its names for the shared ones)."""
    from seqreward.registry import env_names

    table = dict(shared)
    for name in env_names():
        table.update((k, v) for k, v in declared(name).items() if k not in shared)
    if env is not None:
        table.update(declared(env))
    return table
