"""The locks that keep two writers out of one directory: one sweep per output directory, and
one trainer per run directory. Both are ``flock`` locks, released by the OS when their holder
dies."""

from __future__ import annotations

import fcntl
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from seqreward.errors import UsageError

RUN_LOCK = ".run.lock"
SWEEP_LOCK = ".sweep.lock"


@contextmanager
def run_lock(run_dir: Path) -> Iterator[None]:
    """Hold ``run_dir``'s lock (created with the directory), waiting while another process
    holds it: a worker that outlived its sweep's driver keeps training its run, and a restarted
    sweep waits for it instead of writing beside it."""
    run_dir.mkdir(parents=True, exist_ok=True)
    with (run_dir / RUN_LOCK).open("w") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)  # released by the OS when its holder dies
        yield


@contextmanager
def sweep_lock(out: Path) -> Iterator[None]:
    """One sweep at a time per output directory (two would train the same runs twice)."""
    out.mkdir(parents=True, exist_ok=True)
    with (out / SWEEP_LOCK).open("w") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise UsageError(
                f"another sweep is writing to {out} (it holds {out / SWEEP_LOCK}); "
                "wait for it to finish or give this one another --out."
            ) from None
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
