import itertools
import os
import shutil
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from hygiene import pytest_configure, pytest_sessionfinish, real_temp_dir  # noqa: F401 (hooks)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(1234)


@pytest.fixture(scope="session", autouse=True)
def _library_dirs_for_the_session(tmp_path_factory: pytest.TempPathFactory) -> Iterator[None]:
    """Keep what libraries write by default out of the system temp directory, for the session's
    fixtures too (module- and session-scoped fixtures run before the per-test one below).

    SB3's logger (``stable_baselines3.common.logger.configure``, called by every ``learn()``
    without ``tensorboard_log``) makes ``$SB3_LOGDIR``, else ``<tempdir>/SB3-<date>``: here, a
    folder in pytest's base temp dir (pytest keeps the last 3 runs'), made only if SB3 logs.
    Ray puts its sessions in ``$RAY_TMPDIR/ray``, else ``/tmp/ray``: a short folder, made by Ray
    only if a test starts it and removed at the end (not under pytest's temp dirs: Ray's Unix
    sockets live below it, and their paths may not exceed 107 bytes). Ray's workers run at
    niceness 15 (``RAY_worker_niceness``): beside the other xdist worker's training they got a
    tenth of a core, and the Ray tests took minutes; here they run at the tests' own priority.
    Subprocesses and spawned workers inherit these variables.

    The system temp directory itself, numba's cache and hypothesis' database are redirected
    before collection, and the session checked at its end, by the hooks of ``hygiene.py``.
    """
    ray_dir = real_temp_dir() / f"sr-ray-{os.getpid()}"
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("SB3_LOGDIR", str(tmp_path_factory.getbasetemp() / "sb3-logs"))
        patch.setenv("RAY_TMPDIR", str(ray_dir))
        patch.setenv("RAY_worker_niceness", "0")
        yield
    shutil.rmtree(ray_dir, ignore_errors=True)


@pytest.fixture(autouse=True)
def _sb3_logs_and_working_dir_in_tmp_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Each test's SB3 logs (see above) go to ``tmp_path / "sb3-logs"``, made only if SB3 logs,
    and each test runs from ``tmp_path``: a command's default output path (``runs/...``) lands
    there, never in the repository (tests name repository files by absolute path). The notes a
    command run in the test's process printed are forgotten after it (each is printed once
    per process, and a later test may look for one)."""
    from seqreward.errors import NOTES_VARIABLE  # not at import: before hygiene's redirects

    monkeypatch.delenv(NOTES_VARIABLE, raising=False)
    monkeypatch.setenv("SB3_LOGDIR", str(tmp_path / "sb3-logs"))
    monkeypatch.chdir(tmp_path)


def all_alignment_paths(n_rows: int, n_cols: int):
    """Every monotone alignment path from (0, 0) to (n_rows-1, n_cols-1), as 0/1 matrices."""

    def extend(path):
        i, j = path[-1]
        if (i, j) == (n_rows - 1, n_cols - 1):
            yield path
            return
        for di, dj in ((1, 0), (0, 1), (1, 1)):
            if i + di < n_rows and j + dj < n_cols:
                yield from extend([*path, (i + di, j + dj)])

    for path in extend([(0, 0)]):
        matrix = np.zeros((n_rows, n_cols))
        matrix[tuple(zip(*path, strict=True))] = 1.0
        yield matrix


def grid_paths(start, n_steps, n_rows, n_cols, blocked=()):
    """Every sequence of cells after each of n_steps moves (down, right, up, left, stay)."""
    moves = ((1, 0), (0, 1), (-1, 0), (0, -1), (0, 0))
    for actions in itertools.product(range(5), repeat=n_steps):
        r, c = start
        cells = []
        for a in actions:
            nr, nc = r + moves[a][0], c + moves[a][1]
            if 0 <= nr < n_rows and 0 <= nc < n_cols and (nr, nc) not in blocked:
                r, c = nr, nc
            cells.append((r, c))
        yield tuple(cells)
