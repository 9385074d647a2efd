"""Where a sweep's runs train: ``local`` (a spawn-started process pool, fork breaks MuJoCo's EGL
context; with one worker, this process) and ``ray`` (one Ray task per run, its CPUs and GPUs
declared). A backend is a :data:`Submit` function: ``(run, status)`` pairs in, ``(run, status,
summary or exception)`` out as runs finish."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from typing import Any

from seqreward.errors import UsageError
from seqreward.experiments.sweep.schema import RunSpec
from seqreward.experiments.sweep.worker import die_with_driver, execute_run

BACKENDS = ("local", "ray")

# A backend: the runs to train with their statuses in, each run's summary (or the exception it
# raised) out, in the order runs finish.
Submit = Callable[[list[tuple[RunSpec, str]]], Iterator[tuple[RunSpec, str, Any]]]


def local_backend(workers: int, progress: bool = False) -> Submit:
    """A spawn-started pool of ``workers`` processes on this machine (fewer for fewer runs),
    each killed with the driver (:func:`~seqreward.experiments.sweep.worker.die_with_driver`).
    One worker is no pool: the runs train one after another in this process, as ``train``
    trains one (a debugger and a traceback see the run itself; no process start per sweep;
    with ``progress``, each run's own bar under the sweep's)."""

    def in_process(todo: list[tuple[RunSpec, str]]) -> Iterator[tuple[RunSpec, str, Any]]:
        for run, status in todo:
            try:
                summary = execute_run(run, progress=progress)
            except Exception as error:  # the sweep goes on, as a pool's worker would
                yield run, status, error
            else:
                yield run, status, summary

    def submit(todo: list[tuple[RunSpec, str]]) -> Iterator[tuple[RunSpec, str, Any]]:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        context = multiprocessing.get_context("spawn")
        pool = ProcessPoolExecutor(
            max_workers=min(workers, len(todo)),
            mp_context=context,
            initializer=die_with_driver,
            initargs=(os.getpid(),),
        )
        try:
            futures = {pool.submit(execute_run, run): (run, status) for run, status in todo}
            for future in as_completed(futures):
                run, status = futures[future]
                error = future.exception()
                yield run, status, error if error is not None else future.result()
        finally:
            pool.shutdown(wait=True, cancel_futures=True)

    return in_process if workers == 1 else submit


def ray_backend(address: str | None, workers: int | None, cpus: float, gpus: float) -> Submit:
    """One Ray task per run, declaring ``cpus`` and ``gpus`` and retried twice if its worker
    dies: on the cluster at ``address``, or on a new local instance of ``workers * cpus`` CPUs
    (all cores without ``workers``), shut down after the sweep."""

    def submit(todo: list[tuple[RunSpec, str]]) -> Iterator[tuple[RunSpec, str, Any]]:
        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
        try:
            import ray
        except ImportError as error:
            raise UsageError(
                "--backend ray needs Ray: pip install 'seqreward[cluster]' (or pip install ray)."
            ) from error

        from seqreward.training.resume import ALLOW_VERSION_CHANGE

        started = not ray.is_initialized()
        if started and address:  # a cluster's workers get only what the driver passes on
            passed = {k: os.environ[k] for k in (ALLOW_VERSION_CHANGE,) if k in os.environ}
            env = {"runtime_env": {"env_vars": passed}} if passed else {}
            ray.init(address=address, log_to_driver=False, **env)
        elif started:
            num_cpus = int(workers * cpus) if workers else os.cpu_count()
            ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
        try:
            remote = ray.remote(execute_run).options(num_cpus=cpus, num_gpus=gpus, max_retries=2)
            pending = {remote.remote(run): (run, status) for run, status in todo}
            while pending:
                ready, _ = ray.wait(list(pending), num_returns=1)
                run, status = pending.pop(ready[0])
                try:
                    yield run, status, ray.get(ready[0])
                except Exception as error:  # a RayTaskError wraps the run's exception
                    yield run, status, error
        finally:
            if started:
                ray.shutdown()

    return submit
