"""Pytest hooks that keep the suite's files in its own folders, and fail the session otherwise.

At configure time the session gets a private system temp directory (``TMPDIR`` and
:data:`tempfile.tempdir`, inherited by subprocesses and spawned workers), so whatever a library
writes "to /tmp" lands where it can be checked, and libraries that cache get pytest's cache
directory (``.pytest_cache/d/``, git-ignored and kept between runs, so numba compiles a kernel
once per checkout rather than once per session; with ``-p no:cacheprovider``, a ``caches``
folder of the private temp dir):

- numba's on-disk cache (``NUMBA_CACHE_DIR``), which otherwise writes into the package's
  ``__pycache__``; hypothesis' example database, which otherwise makes ``.hypothesis/`` in the
  working directory; torch's inductor cache (``TORCHINDUCTOR_CACHE_DIR``), which otherwise
  makes ``torchinductor_<user>`` in the system temp directory; JAX's persistent compilation
  cache (``JAX_COMPILATION_CACHE_DIR``), off by default, on here to spare each CrossQ process
  its compilation, and XLA's unoptimised CPU backend (``XLA_FLAGS``) for the compiles left.

When the session ends, the private temp directory must hold nothing but pytest's own folder
(``pytest-of-<user>``), the real temp directory no new folder of a library we redirect
(``SB3-*``, ``ray``, ``sr-ray-*``), and ``git status --ignored`` of the repository no new path
outside pytest's cache and ``__pycache__``; a violation is reported and fails the session. The
private directory is removed after a clean, passing session and kept otherwise, for a look.
Under pytest-xdist (``-n``) the controller does all of this once: its workers inherit the
private directory and caches through the environment. Used by ``tests/conftest.py``;
``tests/test_hygiene.py`` runs a session that breaks each rule.
"""

from __future__ import annotations

import fnmatch
import getpass
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

REDIRECTED_PATTERNS = ("SB3-*", "ray", "sr-ray-*")
STATE = pytest.StashKey[dict]()
REAL_TMPDIR = "SEQREWARD_TESTS_REAL_TMPDIR"
NO_CACHE_DIR = "caches"  # in the private temp dir, when pytest runs without its cache


def _git_status(repo: Path) -> set[str] | None:
    """The repository's untracked and ignored paths, or None outside a git checkout."""
    try:
        result = subprocess.run(
            ["git", "status", "--porcelain", "--ignored"],
            cwd=repo,
            capture_output=True,
            text=True,
            check=True,
        )
    except (OSError, subprocess.CalledProcessError):
        return None  # not a git checkout: nothing to compare
    # new paths only (untracked "??", ignored "!!"): a tracked file edited while the suite runs
    # is the developer's, not a test's
    return {line[3:] for line in result.stdout.splitlines() if line[:2] in ("??", "!!")}


def _allowed_in_repo(path: str) -> bool:
    return path.startswith(".pytest_cache") or path.rstrip("/").endswith("__pycache__")


def _is_xdist_worker(config: pytest.Config) -> bool:
    return hasattr(config, "workerinput")


def _cache_dir(config: pytest.Config, name: str) -> str:
    """pytest's cache folder ``name``; without the cache plugin (``-p no:cacheprovider``) a
    folder of the session's private temp dir, removed with it."""
    cache = getattr(config, "cache", None)
    if cache is not None:
        return str(cache.mkdir(name))
    path = Path(tempfile.gettempdir()) / NO_CACHE_DIR / name
    path.mkdir(parents=True, exist_ok=True)
    return str(path)


def _redirect_caches(config: pytest.Config) -> None:
    os.environ.setdefault("NUMBA_CACHE_DIR", _cache_dir(config, "numba"))
    os.environ.setdefault("TORCHINDUCTOR_CACHE_DIR", _cache_dir(config, "torchinductor"))
    # XLA's compiled CrossQ steps, shared by the suite's processes (a CrossQ run compiles ~100
    # executables, 30-60 s; a killed-and-resumed run is three processes)
    os.environ.setdefault("JAX_COMPILATION_CACHE_DIR", _cache_dir(config, "jax"))
    os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "0")
    os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_ENTRY_SIZE_BYTES", "0")
    # and compiled with XLA's cheap CPU backend: the suite's nets are tiny, so the optimiser's
    # passes cost far more than they save (a cold CrossQ process: ~40 -> ~30 s of CPU); every
    # process of the suite compiles the same way, so kill-and-resume stays bit for bit
    os.environ.setdefault(
        "XLA_FLAGS", "--xla_backend_optimization_level=0 --xla_llvm_disable_expensive_passes=true"
    )
    from hypothesis.configuration import set_hypothesis_home_dir

    set_hypothesis_home_dir(_cache_dir(config, "hypothesis"))  # per process: no env var


def pytest_configure(config: pytest.Config) -> None:
    if _is_xdist_worker(config):
        # A pytest-xdist worker inherits the controller's private TMPDIR and cache folders
        # through its environment, and the controller checks everything once all workers are
        # done (a worker that checked the real temp dir would see its sibling's Ray folder).
        _redirect_caches(config)
        return
    real = Path(tempfile.gettempdir())
    private = Path(tempfile.mkdtemp(prefix="sr-", dir=real))  # short: Unix socket paths below
    os.environ[REAL_TMPDIR] = str(real)
    os.environ["TMPDIR"] = str(private)
    tempfile.tempdir = None  # gettempdir() reads TMPDIR again
    _redirect_caches(config)
    repo = Path(config.rootpath)
    config.stash[STATE] = {
        "real": real,
        "private": private,
        "real_before": {p.name for p in real.iterdir()},
        "repo": repo,
        "repo_before": _git_status(repo),
    }


def real_temp_dir() -> Path:
    """The system temp directory as it was before the session's private one replaced it (in
    pytest-xdist workers too): for what needs short paths (Ray's Unix sockets may not exceed
    107 bytes)."""
    return Path(os.environ.get(REAL_TMPDIR) or tempfile.gettempdir())


def find_violations(state: dict) -> list[str]:
    """What the session left where it should not have, one line each."""
    problems = []
    own = f"pytest-of-{getpass.getuser()}"
    for entry in sorted(p.name for p in state["private"].iterdir()):
        if entry not in (own, NO_CACHE_DIR):
            problems.append(f"system temp dir: {entry}")
    for entry in sorted({p.name for p in state["real"].iterdir()} - state["real_before"]):
        if any(fnmatch.fnmatch(entry, pattern) for pattern in REDIRECTED_PATTERNS):
            problems.append(f"{state['real']}: {entry}")
    before, after = state["repo_before"], _git_status(state["repo"])
    if before is not None and after is not None:
        for path in sorted(after - before):
            if not _allowed_in_repo(path):
                problems.append(f"repository: {path}")
    return problems


@pytest.hookimpl(trylast=True)  # after the session fixtures' teardown (the Ray folder)
def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    state = session.config.stash.get(STATE, None)
    if state is None:
        return
    problems = find_violations(state)
    if problems:
        reporter = session.config.pluginmanager.get_plugin("terminalreporter")
        lines = ["tests wrote outside their temporary folders:", *problems]
        if reporter is not None:
            reporter.write_line("\n".join(lines), red=True, bold=True)
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
    elif exitstatus == 0:
        shutil.rmtree(state["private"], ignore_errors=True)
