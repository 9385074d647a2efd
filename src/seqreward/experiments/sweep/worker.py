"""What a sweep's worker processes run: :func:`execute_run` (one run, under its run lock) and
:func:`die_with_driver`, the local pool's worker initializer.

Spawned pool workers and Ray workers find these functions by module path
(``seqreward.experiments.sweep.worker``), so they stay top-level functions of this module."""

from __future__ import annotations

import json
import os
import shutil
import signal
import sys
from typing import Any

from seqreward.experiments.sweep.locking import run_lock
from seqreward.experiments.sweep.schema import RunSpec
from seqreward.experiments.sweep.status import run_status
from seqreward.registry import get_env


def execute_run(run: RunSpec, progress: bool = False) -> dict[str, Any]:
    """Train, continue or (already finished) just read one run in this process; returns its
    summary (``progress``: the run's own bar; a pool's workers show none, their bars would
    interleave). The status is taken again here, so a retried task (Ray retries a task whose worker
    died) continues from the checkpoint its first attempt wrote.

    The run's directory is locked while it trains (``.run.lock``): a worker that outlived its
    sweep's driver (a killed Ray driver leaves its cluster's tasks running for a while) keeps
    training its run, and a restarted sweep waits for it, then finds the run done or resumes
    it -- never two writers in one run directory.
    """
    with run_lock(run.path):
        status = run_status(run)
        if status == "done":
            return json.loads((run.path / "summary.json").read_text())
        if status == "new":
            shutil.rmtree(run.path / "tb", ignore_errors=True)  # a killed attempt's events
        spec = get_env(run.env, module=type(run.config).__module__)
        return spec.train(run.config, run.path, resume=status == "resume", progress=progress)


def die_with_driver(driver: int) -> None:
    """Pool-worker initializer: the worker is killed when the sweep that started it dies (a
    SIGKILL or SIGTERM to the driver alone would otherwise leave it training, unseen). Linux's
    PR_SET_PDEATHSIG; elsewhere the worker outlives a killed driver until its run ends (its run
    lock keeps a restarted sweep from writing beside it)."""
    import ctypes
    import ctypes.util

    if not sys.platform.startswith("linux"):
        return
    libc = ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)
    pr_set_pdeathsig = 1
    libc.prctl(pr_set_pdeathsig, signal.SIGKILL)
    if os.getppid() != driver:  # the driver died before the call above
        os._exit(1)
