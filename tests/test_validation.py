"""The diagnosis's validation: stage 1 sees no training record, stage 2 is up to date."""

import builtins
import importlib.util
import io
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parent.parent
RESULTS = (REPO / "results").resolve()


def _script():
    spec = importlib.util.spec_from_file_location(
        "validate_diagnosis", REPO / "scripts" / "validate-diagnosis.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_diagnosis_opens_nothing_under_results(monkeypatch):
    """Every file open, at the Python and the OS level, and numpy's loads are watched while
    stage 1 scores the nav and humanoid cells: none may touch ``results/``."""
    opened = []

    def guard(real):
        def watched(file, *args, **kwargs):
            if isinstance(file, str | os.PathLike):
                path = Path(os.fsdecode(file)).resolve()
                if path.is_relative_to(RESULTS):
                    opened.append(path)
                    raise AssertionError(f"the diagnosis opened a training record: {path}")
            return real(file, *args, **kwargs)

        return watched

    monkeypatch.setattr(builtins, "open", guard(builtins.open))
    monkeypatch.setattr(io, "open", guard(io.open))
    monkeypatch.setattr(os, "open", guard(os.open))
    monkeypatch.setattr(np, "load", guard(np.load))
    rows = _script().scores(sweeps=("nav", "humanoid-cpu"))
    assert not opened
    assert {r["env"] for r in rows} == {"nav", "humanoid"}
    assert len(rows) == 2 * 7 + 6 * 4  # every cell of both sweeps scored
    # and the guard does catch a record being read
    with pytest.raises(AssertionError, match="training record"):
        open(REPO / "results" / "nav" / "sweep.json")


def test_the_committed_validation_matches_the_records():
    result = subprocess.run(
        [sys.executable, str(REPO / "scripts" / "validate-diagnosis.py"), "validate", "--check"],
        capture_output=True,
        text=True,
        cwd=REPO,
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_the_prospective_summary_counts_decided_predictions_and_names_each_miss():
    """Hand-made rows: one hit, one miss, one pending. The summary counts them and names the
    miss with its prediction and outcome; the sweep files' records folders are their --out."""
    script = _script()
    row = {"task": "push", "reward": "orca", "prediction": "learns", "outcome": "0.000"}
    rows = [
        {**row, "verdict": "miss"},
        {**row, "reward": "ot", "prediction": "does not learn", "verdict": "hit"},
        {**row, "reward": "dtw", "outcome": "", "verdict": ""},
    ]
    (summary,) = script.prospective_summary(rows)
    assert summary == {
        "predictions": 3,
        "decided": 2,
        "hits": 1,
        "pending": 1,
        "misses": "push orca (predicted learns, outcome 0.000)",
    }
    assert (
        script.records_dir("metaworld-tuning-tot") == REPO / "results/metaworld-tuning/temporal-ot"
    )
    assert script.records_dir("metaworld-cpu") == REPO / "results/metaworld-cpu"
