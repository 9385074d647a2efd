"""Reports over run directories: ``seqreward report DIR``.

Finds every run under DIR (a directory holding ``summary.json`` and ``config.json``, of any
registered env, from a sweep or not) and writes::

    DIR/summary.csv          one row per run: task, reward, seed, algo, its scores, compute
    DIR/per_task.csv         per (setting, score, task, method): mean over seeds, 95% bootstrap
                             CI (and the env's floor, when it declares one)
    DIR/aggregate.csv        per (setting, score, method): IQM over tasks x seeds and
                             P(reference > method), with rliable's stratified-bootstrap 95% CIs
    DIR/report.md            the tables and figures (figures in DIR/report_figures/)
    DIR/report.html          the same, self-contained: figures and policy.gif rollouts embedded

The scores: every run's final success and the mean of its last three evaluations
(:data:`SCORES`), and those the env declares (``EnvSpec.report.scores``, which also names the
shared two in the env's own words); learning curves of ``success`` and the env's other curves
(``EnvSpec.report.curves``). The statistics are :mod:`seqreward.evaluation.statistics`'.

A *setting* is an algorithm plus whatever config fields differ between runs of that algorithm
(``crossq (crossq_critic_width=1024)``); seeds are pooled within a setting only. With one seed
a CI is undefined and shown as ``n/a``; runs a sweep has not finished yet (``DIR/sweep.json``
lists them) are counted and listed, not guessed.

The package's modules, by concern: :mod:`.scores` (the scores and curves analysed and their
names), :mod:`.records` (finding and reading runs), :mod:`.matrices` (score matrices for
rliable), :mod:`.tables` and :mod:`.figures` (each section's blocks and CSV rows),
:mod:`.render` (Markdown and HTML) and :mod:`.build` (:func:`write_report`).
"""

from __future__ import annotations

from seqreward.experiments.report.build import write_report
from seqreward.experiments.report.figures import FIGURES, method_colors
from seqreward.experiments.report.matrices import ScoredRun, score_matrices
from seqreward.experiments.report.records import (
    RUN_FIELDS,
    SUMMARY_FIELDS,
    RunRecord,
    discover_runs,
    expected_runs,
    summary_fields,
)
from seqreward.experiments.report.render import Block
from seqreward.experiments.report.scores import (
    CURVES,
    SCORES,
    curve_table,
    declared_scores,
    lower_is_better,
    score_table,
)

__all__ = [
    "CURVES",
    "FIGURES",
    "RUN_FIELDS",
    "SCORES",
    "SUMMARY_FIELDS",
    "Block",
    "RunRecord",
    "ScoredRun",
    "curve_table",
    "declared_scores",
    "discover_runs",
    "expected_runs",
    "lower_is_better",
    "method_colors",
    "score_matrices",
    "score_table",
    "summary_fields",
    "write_report",
]
