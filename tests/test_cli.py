"""Subprocess smoke tests of the console script."""

import json
import subprocess
import sys


def run_cli(*args, check=True):
    return subprocess.run(
        [sys.executable, "-m", "seqreward.cli", *args], capture_output=True, text=True, check=check
    )


def test_showcase_writes_its_results_and_ranks_order(tmp_path):
    result = run_cli("showcase", "--out", str(tmp_path), "--frames", "16")
    assert "sdtw+" in result.stdout
    totals = json.loads((tmp_path / "totals.json").read_text())
    assert set(totals) == {"ot", "dtw", "sdtw", "dtw+", "sdtw+", "temporal-ot", "orca"}
    # Proposition 2 visible in the output: OT scores the reversed learner like the in-order one
    assert abs(totals["ot"]["in-order"] - totals["ot"]["reversed"]) < 1e-9
    assert totals["sdtw+"]["in-order"] > totals["sdtw+"]["reversed"]
    assert (tmp_path / "showcase.png").stat().st_size > 10_000
    assert (tmp_path / "rewards.csv").read_text().startswith("method,learner,step,reward")


def test_methods_lists_every_method():
    out = run_cli("methods").stdout
    for name in ("ot", "dtw", "sdtw", "dtw+", "sdtw+", "temporal-ot", "orca"):
        assert name in out


def test_bad_arguments_fail_with_a_message():
    result = run_cli("showcase", "--frames", "1", check=False)
    assert result.returncode == 2 and "--frames must be >= 2" in result.stderr
