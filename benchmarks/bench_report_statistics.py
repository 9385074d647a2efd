"""Speed of the report's bootstrapped statistics against rliable's own, measured in the same run.

    .venv/bin/python benchmarks/bench_report_statistics.py [--reps N]

A report (``seqreward report``, ``scripts/render-results.py``) draws rliable's stratified
bootstrap for every (score, method): the statistic is called once per resample. This times one
IQM and one P(SDTW+ > OT) interval over a six-task, three-seed sweep with the statistic of
:mod:`seqreward.evaluation.statistics` and with rliable's (scipy's trim_mean, Mann-Whitney U),
checks the intervals are identical, and prints the ratio.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from rliable import metrics

from seqreward.evaluation.statistics import (
    _rliable_intervals,
    interquartile_mean,
    probability_of_improvement,
)


def timed(score_dict, func, reps: int) -> tuple[float, dict]:
    start = time.perf_counter()
    intervals = _rliable_intervals(score_dict, func, reps, seed=0)
    return time.perf_counter() - start, intervals


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=2000, help="bootstrap resamples")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    sdtw, ot = np.round(rng.random((2, 3, 6)), 1)  # (runs, tasks) each, ties as in real scores
    cases = {
        "IQM": (
            {"sdtw+": sdtw},
            lambda x: np.array([interquartile_mean(x)]),
            lambda x: np.array([metrics.aggregate_iqm(x)]),
        ),
        "P(SDTW+ > OT)": (
            {"ot": [sdtw, ot]},
            lambda x, y: np.array([probability_of_improvement(x, y)]),
            lambda x, y: np.array([metrics.probability_of_improvement(x, y)]),
        ),
    }
    print(f"{'statistic':<16}{'seqreward s':>12}{'rliable s':>12}{'speed-up':>10}  identical")
    for name, (scores, ours, theirs) in cases.items():
        timed(scores, ours, 10), timed(scores, theirs, 10)  # warm-up: imports, first calls
        ours_s, ours_ci = timed(scores, ours, args.reps)
        theirs_s, theirs_ci = timed(scores, theirs, args.reps)
        same = ours_ci == theirs_ci
        print(f"{name:<16}{ours_s:>12.3f}{theirs_s:>12.3f}{theirs_s / ours_s:>9.1f}x  {same}")


if __name__ == "__main__":
    main()
