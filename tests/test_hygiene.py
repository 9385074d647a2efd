"""The suite's own hygiene check (``tests/hygiene.py``) fails a session that leaves files behind.

Each case runs a one-test pytest session in a subprocess, in a fresh git repository, with its
own system temp directory, and reads the session's exit code and report; serially and under
pytest-xdist (the controller checks what its workers left).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

CASES = {
    "clean": ("tmp_path.joinpath('fine.txt').write_text('x')", None),
    "temp dir": (
        "Path(tempfile.gettempdir()).joinpath('leak.txt').write_text('x')",
        "system temp dir: leak.txt",
    ),
    "library folder in the real temp dir": (
        "Path(tempfile.gettempdir()).parent.joinpath('SB3-2026').mkdir()",
        ": SB3-2026",
    ),
    "repository": ("Path('results').mkdir(); Path('results/out.csv').write_text('x')", "results/"),
}


# every case serially; under pytest-xdist (a controller and one worker) a clean session and one
# that leaves a file: the controller's check of what its worker left is the same for every case
RUNS = [(case, 0) for case in CASES] + [("clean", 1), ("temp dir", 1)]


@pytest.mark.parametrize(
    ("case", "workers"), RUNS, ids=[f"{c}-{'xdist' if w else 'serial'}" for c, w in RUNS]
)
def test_a_session_that_leaves_files_behind_fails(tmp_path: Path, case: str, workers: int) -> None:
    body, message = CASES[case]
    repo = tmp_path / "repo"
    repo.mkdir()
    subprocess.run(["git", "init", "-q"], cwd=repo, check=True)
    (repo / "test_case.py").write_text(
        f"import tempfile\nfrom pathlib import Path\n\n\ndef test_case(tmp_path):\n    {body}\n"
    )
    temp = tmp_path / "tmp"
    temp.mkdir()
    env = {**os.environ, "TMPDIR": str(temp), "PYTHONPATH": str(Path(__file__).parent)}
    result = subprocess.run(
        [sys.executable, "-m", "pytest", "-p", "hygiene", "-q", "-n", str(workers), "test_case.py"],
        cwd=repo,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    if message is None:
        assert result.returncode == 0, result.stdout[-2000:]
        assert list(temp.iterdir()) == []  # the private temp dir of a clean session is removed
    else:
        assert result.returncode == 1, result.stdout[-2000:]
        assert "tests wrote outside their temporary folders" in result.stdout
        assert message in result.stdout, result.stdout[-2000:]
        assert "1 passed" in result.stdout  # the test itself passed; the check failed it
