"""Speed of the report's bootstrapped statistics against rliable's own, measured in the same run.

    .venv/bin/python benchmarks/bench_report_statistics.py [--reps N]

A report (``seqreward report``, ``scripts/render-results.py``) draws rliable's stratified
bootstrap for every (score, method). This times one IQM and one P(SDTW+ > OT) interval over a
six-task, three-seed sweep with :mod:`seqreward.evaluation.statistics` (every resample in one
array operation) and with rliable's ``get_interval_estimates`` and its own statistics (scipy's
trim_mean, Mann-Whitney U; one call per resample), checks the intervals are identical, and
prints the ratio.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np
from rliable import library, metrics

from seqreward.evaluation.statistics import improvement_estimates, iqm_estimates


def rliable_intervals(score_dict, statistic, reps: int) -> dict:
    np.random.seed(0)  # noqa: NPY002 (rliable draws from the global stream)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        points, intervals = library.get_interval_estimates(
            score_dict, statistic, reps=reps, random_state=np.random.RandomState(0)
        )
    return {k: (points[k][0], intervals[k][0, 0], intervals[k][1, 0]) for k in score_dict}


def timed(function, *args) -> tuple[float, dict]:
    start = time.perf_counter()
    result = function(*args)
    return time.perf_counter() - start, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=2000, help="bootstrap resamples")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    sdtw, ot = np.round(rng.random((2, 3, 6)), 1)  # (runs, tasks) each, ties as in real scores
    cases = {
        "IQM": (
            lambda reps: iqm_estimates({"sdtw+": sdtw}, reps=reps, seed=0),
            lambda reps: rliable_intervals(
                {"sdtw+": sdtw}, lambda x: np.array([metrics.aggregate_iqm(x)]), reps
            ),
        ),
        "P(SDTW+ > OT)": (
            lambda reps: improvement_estimates({"sdtw+": sdtw, "ot": ot}, "sdtw+", reps, seed=0),
            lambda reps: rliable_intervals(
                {"ot": [sdtw, ot]},
                lambda x, y: np.array([metrics.probability_of_improvement(x, y)]),
                reps,
            ),
        ),
    }
    print(f"{'statistic':<16}{'seqreward s':>12}{'rliable s':>12}{'speed-up':>10}  identical")
    for name, (ours, theirs) in cases.items():
        ours(10), theirs(10)  # warm-up: imports, first calls
        ours_s, ours_ci = timed(ours, args.reps)
        theirs_s, theirs_ci = timed(theirs, args.reps)
        same = ours_ci == theirs_ci
        print(f"{name:<16}{ours_s:>12.3f}{theirs_s:>12.3f}{theirs_s / ours_s:>9.1f}x  {same}")


if __name__ == "__main__":
    main()
