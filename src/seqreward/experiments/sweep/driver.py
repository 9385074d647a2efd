"""The sweep driver: :func:`run_sweep` trains every unfinished run of a sweep on a backend,
records each failed run's traceback in its directory, and reports every run's result."""

from __future__ import annotations

import os
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from seqreward.errors import UsageError
from seqreward.experiments.run_files import read_json_record
from seqreward.experiments.sweep.backends import BACKENDS, local_backend, ray_backend
from seqreward.experiments.sweep.locking import sweep_lock
from seqreward.experiments.sweep.schema import RunSpec, Sweep
from seqreward.experiments.sweep.status import plan_sweep
from seqreward.io import remove_partial_writes, write_json, write_text

# A failed run's directory holds its error's traceback here until a rerun finishes it.
FAILED_FILE = "failed.txt"


@dataclass(frozen=True)
class RunResult:
    """What a sweep did with one run: ``skipped`` (already finished), ``trained``, ``resumed``
    (continued from a checkpoint) or ``failed`` (``error``: its traceback, as in its
    ``failed.txt``)."""

    run: RunSpec
    status: str
    summary: dict[str, Any] | None = None
    error: str = ""


class SweepFailed(RuntimeError):
    """Some runs of a sweep failed; the others finished. ``results`` holds every run's result."""

    def __init__(self, results: list[RunResult]) -> None:
        self.results = results
        failed = [r for r in results if r.status == "failed"]
        lines = [
            f"  {r.run.path}: {r.error.strip().splitlines()[-1]} (traceback: "
            f"{r.run.path / FAILED_FILE})"
            for r in failed
        ]
        super().__init__(
            f"{len(failed)} of {len(results)} runs failed:\n"
            + "\n".join(lines)
            + "\nFix the cause and rerun the same command: finished runs are skipped."
        )


def run_sweep(
    sweep: Sweep,
    out: str | Path,
    backend: str = "local",
    workers: int | None = None,
    address: str | None = None,
    progress: bool = True,
) -> list[RunResult]:
    """Train every unfinished run of ``sweep`` into ``out``; returns one result per run.

    Args:
        sweep: the validated sweep.
        out: the sweep directory (created; made absolute, as a cluster's workers get it);
            ``out/sweep.json`` records the sweep.
        backend: ``local`` (spawn process pool) or ``ray``.
        workers: runs at once on the local backend (default ``cores // cpus_per_run``); with a
            new local Ray instance, its CPU count is ``workers * cpus_per_run``.
        address: an existing Ray cluster (``ray``: ``auto`` or ``HOST:PORT``); None starts a
            local instance.
        progress: a tqdm bar over runs.

    Raises:
        ValueError: an invalid config, a run directory holding another config, or another sweep
            running on ``out`` -- before anything is trained.
        SweepFailed: after every other run finished, when some runs failed (each failed run's
            traceback, a pool's or Ray worker's included, is in its directory's ``failed.txt``,
            removed when a rerun finishes it).
    """
    from tqdm.auto import tqdm

    from seqreward.errors import note
    from seqreward.training.schedule import rounding_note

    _check_arguments(backend, workers, address)
    out = Path(os.path.abspath(out))  # a cluster's workers resolve a relative path elsewhere
    plan = plan_sweep(sweep, out)
    with sweep_lock(out):
        remove_partial_writes(out)  # a killed sweep's half-written sweep.json (runs: their own)
        write_json(out / "sweep.json", sweep.to_dict())
        results = {
            run.path: RunResult(run, "skipped", summary=read_json_record(run.path / "summary.json"))
            for run, status in plan
            if status == "done"
        }
        todo = [(run, status) for run, status in plan if status != "done"]
        for message in dict.fromkeys(rounding_note(run.config) for run, _ in todo):
            if message is not None:  # here once, not in each worker
                note(message)
        if todo:
            if backend == "local":
                cores = os.cpu_count() or 1
                n_workers = workers or max(1, int(cores // sweep.cpus_per_run))
                submit = local_backend(n_workers, progress=progress)
            else:
                submit = ray_backend(address, workers, sweep.cpus_per_run, sweep.gpus_per_run)
            bar = tqdm(
                total=len(plan),
                initial=len(plan) - len(todo),
                desc=f"sweep {out.name}",
                unit="run",
                disable=not progress,
            )
            for run, status, value in submit(todo):
                result = results[run.path] = _record_result(run, status, value)
                shown = "FAILED" if result.status == "failed" else f"{value['final_success']:.2f}"
                bar.set_postfix_str(f"{run.label}: {shown}")
                bar.update()
            bar.close()
    ordered = [results[run.path] for run, _ in plan]
    if any(r.status == "failed" for r in ordered):
        raise SweepFailed(ordered)
    return ordered


def _check_arguments(backend: str, workers: int | None, address: str | None) -> None:
    if backend not in BACKENDS:
        raise UsageError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}.")
    if workers is not None and workers < 1:
        raise UsageError(f"workers must be >= 1, got {workers}.")
    if address and backend != "ray":
        raise UsageError("--address is for --backend ray; add --backend ray or drop --address.")


def _record_result(run: RunSpec, status: str, value: Any) -> RunResult:
    """One finished submission as its result: a failure's whole traceback into the run's
    ``failed.txt`` (its own record), a success clears an earlier one."""
    if isinstance(value, BaseException):
        # the whole chain: a pool's worker's traceback is the error's __cause__
        message = "".join(traceback.format_exception(value)).rstrip("\n")
        run.path.mkdir(parents=True, exist_ok=True)
        write_text(run.path / FAILED_FILE, message + "\n")
        return RunResult(run, "failed", error=message)
    (run.path / FAILED_FILE).unlink(missing_ok=True)
    return RunResult(run, "resumed" if status == "resume" else "trained", summary=value)
