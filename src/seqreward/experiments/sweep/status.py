"""The status of a sweep's runs before it trains them: ``done``, ``resume`` or ``new``, and a
run directory that holds another config refused."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Sequence
from pathlib import Path

from seqreward.errors import UsageError
from seqreward.experiments.run_files import read_json_record
from seqreward.experiments.sweep.schema import RunSpec, Sweep
from seqreward.training.resume import checkpoint_to_resume


def run_status(run: RunSpec) -> str:
    """``done`` (summary reaches the steps), ``resume`` (a checkpoint to continue from, or the
    previous one a run killed between a checkpoint swap's two renames left in
    ``.checkpoint.old``, which :class:`~seqreward.training.run.Run` resumes from) or ``new``
    (train from scratch). Raises ValueError when the directory holds another config, and a
    UsageError naming a record that is not valid JSON."""
    saved = read_json_record(run.path / "config.json", required=("config",))
    if saved is not None:
        wanted = json.loads(json.dumps(dataclasses.asdict(run.config), default=str))
        requested = saved.get("requested_reward")  # auto: the config holds what it chose
        if requested is not None and requested != wanted.get("reward"):
            raise UsageError(
                f"{run.path} holds a run of reward={requested!r} (it trained "
                f"{saved['config'].get('reward')!r}), but the sweep asks for "
                f"reward={wanted.get('reward')!r}; give the sweep another --out or delete that run."
            )
        chosen = ("reward", "reward_options") if requested is not None else ()
        for key, value in wanted.items():
            if key == "steps" or key in chosen:
                continue
            if key in saved["config"] and saved["config"][key] != value:
                raise UsageError(
                    f"{run.path} holds a run with {key}={saved['config'][key]!r}, but the sweep "
                    f"asks for {key}={value!r}; give the sweep another --out or delete that run."
                )
    summary = read_json_record(run.path / "summary.json")
    if summary is not None and summary.get("steps", 0) >= run.config.steps:
        return "done"
    return "resume" if checkpoint_to_resume(run.path) is not None else "new"


def plan_sweep(sweep: Sweep, out: str | Path) -> list[tuple[RunSpec, str]]:
    """Every run with its status (``done``, ``resume``, ``new``); validates everything first."""
    return [(run, run_status(run)) for run in sweep.runs(out)]


def describe_plan(plan: Sequence[tuple[RunSpec, str]]) -> str:
    """One line per status: how many runs are done, to resume, to train."""
    counts = {s: sum(1 for _, status in plan if status == s) for s in ("done", "resume", "new")}
    return (
        f"{len(plan)} runs: {counts['done']} finished (skipped), {counts['resume']} to resume "
        f"from a checkpoint, {counts['new']} to train"
    )
