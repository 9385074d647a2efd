"""The env registry: a third environment defined in one module (tests/toy_env.py) trains,
sweeps and reports through the generic code with no other change."""

import csv
import json
import os
import subprocess
from pathlib import Path
from unittest.mock import ANY

import pytest

import toy_env  # noqa: F401 - registers the "toy" env
from seqreward.cli import main
from seqreward.registry import EnvSpec, env_names, get_env, register


def test_the_toy_env_is_registered_beside_the_built_ins():
    names = env_names()  # the installed envs (seqreward's entry points) first, then the rest
    assert set(names[:3]) == {"nav", "humanoid", "metaworld"} and names.index("toy") >= 3
    assert get_env("toy").module == "toy_env"
    with pytest.raises(ValueError, match="unknown env 'nope'"):
        get_env("nope")


def test_a_spec_must_name_the_fields_the_house_needs():
    from dataclasses import dataclass

    @dataclass
    class NoSeed:
        task: str = "a"
        reward: str = "sdtw+"
        steps: int = 1

    with pytest.raises(TypeError, match="lacks the field"):
        EnvSpec(name="bad", summary="", config_class=NoSeed, run_class=object, algo_field=None)

    @dataclass
    class Other(NoSeed):
        seed: int = 0
        eval_every: int = 1
        checkpoint_every: int = 1
        threads: int = 1

    with pytest.raises(ValueError, match="already registered by toy_env"):
        register(EnvSpec("toy", "", config_class=Other, run_class=object, algo_field=None))


def test_train_toy_from_the_cli_writes_the_one_run_schema(tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["train", "toy", "--task", "back", "--steps", "128", "--out", str(out)]
    assert main([*argv, "--set", "seed=3", "--no-progress"]) == 0
    assert "sdtw+ on back (ppo), seed 3" in capsys.readouterr().out
    record = json.loads((out / "config.json").read_text())
    assert record["env"] == "toy" and record["env_module"] == "toy_env"
    assert record["config"]["task"] == "back" and record["config"]["seed"] == 3
    summary = json.loads((out / "summary.json").read_text())
    rows = list(csv.DictReader((out / "metrics.csv").open()))
    assert [int(r["step"]) for r in rows] == [64, 128]  # every eval_every, at rollout boundaries
    success = [float(r["success"]) for r in rows]
    assert summary["task"] == "back" and summary["steps"] == 128
    assert summary["final_success"] == success[-1] and summary["best_success"] == max(success)
    assert summary["last3_success"] == pytest.approx(sum(success) / 2)
    assert (out / "model.zip").is_file() and (out / "checkpoint" / "state.pkl").is_file()


def test_sweep_and_report_of_the_toy_env(tmp_path):
    from seqreward.experiments.report import discover_runs
    from seqreward.experiments.sweep import Sweep, run_sweep

    sweep = Sweep(env="toy", tasks=("walk", "back"), rewards=("sdtw+", "ot"), seeds=(0,), steps=64)
    results = run_sweep(sweep, tmp_path / "sweep", workers=2, progress=False)
    assert sorted(r.status for r in results) == ["trained"] * 4
    again = run_sweep(sweep, tmp_path / "sweep", workers=2, progress=False)
    assert [r.status for r in again] == ["skipped"] * 4  # finished runs are not trained again
    assert (tmp_path / "sweep" / "runs" / "back" / "ot" / "seed0" / "summary.json").is_file()

    assert main(["report", str(tmp_path / "sweep")]) == 0
    records, unfinished = discover_runs(tmp_path / "sweep")
    assert not unfinished and {(r.env, r.task, r.reward) for r in records} == {
        ("toy", t, m) for t in ("walk", "back") for m in ("sdtw+", "ot")
    }
    with (tmp_path / "sweep" / "summary.csv").open() as handle:
        finals = {
            (r["task"], r["reward"]): float(r["final_success"]) for r in csv.DictReader(handle)
        }
    for result in results:  # the report's numbers are the runs' own summaries
        key = (result.run.task, result.run.reward)
        assert finals[key] == pytest.approx(result.summary["final_success"])
    assert "Learning curves" in (tmp_path / "sweep" / "report.md").read_text()


def test_a_sweep_grid_crosses_config_values_into_their_own_runs(tmp_path):
    from seqreward.experiments.sweep import plan_sweep, sweep_from_mapping

    data = {"env": "toy", "tasks": ["walk"], "rewards": ["sdtw+", "ot"], "seeds": [0, 1]}
    sweep = sweep_from_mapping({**data, "steps": 64, "grid": {"n_envs": [1, 2, 4]}})
    plan = plan_sweep(sweep, tmp_path)
    assert len(plan) == 2 * 2 * 3 and all(status == "new" for _, status in plan)
    assert len({run.path for run, _ in plan}) == 12  # every grid point its own directory
    first = [run for run, _ in plan if run.seed == 0 and run.reward == "ot"]
    assert [r.config.n_envs for r in first] == [1, 2, 4]
    assert first[1].path.name == "seed0-n_envs_2"
    assert [run.seed for run, _ in plan][:6] == [0] * 6  # seeds outermost
    assert sweep_from_mapping(sweep.to_dict()) == sweep  # sweep.json round-trips
    for bad, message in [
        ({"grid": {"n_envs": []}}, "non-empty list"),
        ({"grid": {"n_envs": ["x"]}}, "wrong type"),
        ({"grid": {"nope": [1]}}, "unknown sweep key"),
        ({"grid": [1]}, "grid must map"),
        ({"grid": {"n_envs": [1]}, "n_envs": 2}, "both a sweep option and a grid field"),
    ]:
        with pytest.raises(ValueError, match=message):
            sweep_from_mapping({**data, "steps": 64, **bad})


def test_a_checkpoint_is_not_resumed_under_other_package_versions(tmp_path, monkeypatch):
    """A checkpoint trained under one MuJoCo (or numpy, torch, ...) is not continued under
    another: the error names the package, both versions, and the pip pin that restores it.
    seqreward's own commit may differ; SEQREWARD_ALLOW_VERSION_CHANGE=1 resumes anyway."""
    from seqreward.errors import UsageError
    from seqreward.training.common import versions
    from toy_env import ToyConfig, ToyRun

    out = tmp_path / "run"
    ToyRun(ToyConfig(steps=128), out, progress=False).run()
    record = json.loads((out / "config.json").read_text())
    assert record["versions"] == {**versions(), "seqreward_commit": ANY}
    # the machine too (a run repeats bit for bit on one machine only), read independently here
    import platform

    cpu_lines = (
        Path("/proc/cpuinfo").read_text().splitlines() if Path("/proc/cpuinfo").is_file() else []
    )
    models = [line.split(":", 1)[1].strip() for line in cpu_lines if line.startswith("model name")]
    assert record["machine"]["cpu"] == (
        models[0] if models else platform.processor() or platform.machine()
    )
    assert record["machine"]["cores"] == os.cpu_count()
    record["versions"]["seqreward_commit"] = "0" * 40  # another commit of ours: resumes
    record["versions"]["jax"] = None  # not installed when it started: not used, not compared
    record["versions"]["numpy"] = "1.26.0"
    record["versions"]["torch"] = "2.12.0+cpu"
    record["versions"]["python"] = "3.10.4"
    (out / "config.json").write_text(json.dumps(record))
    (out / "summary.json").unlink()
    with pytest.raises(UsageError) as refused:
        ToyRun(ToyConfig(steps=256), out, progress=False).run(resume=True)
    message = str(refused.value)
    assert "numpy 1.26.0 (now " in message and "torch 2.12.0+cpu (now " in message
    assert "pip install numpy==1.26.0 torch==2.12.0 and use Python 3.10.4" in message
    assert "jax" not in message and "seqreward_commit" not in message
    assert not (out / "summary.json").exists()  # refused before any training
    monkeypatch.setenv("SEQREWARD_ALLOW_VERSION_CHANGE", "1")
    assert ToyRun(ToyConfig(steps=256), out, progress=False).run(resume=True)["steps"] == 256
    (resumed,) = json.loads((out / "config.json").read_text())["resumed_with"]
    assert resumed == {k: versions()[k] for k in ("numpy", "torch", "python")}


def test_a_run_killed_between_the_checkpoint_swaps_two_renames_resumes_from_the_last_one(
    tmp_path,
):
    import torch

    from toy_env import ToyConfig, ToyRun

    out = tmp_path / "run"
    ToyRun(ToyConfig(steps=128), out, progress=False).run()
    first = list(csv.DictReader((out / "metrics.csv").open()))
    (out / "checkpoint").rename(out / ".checkpoint.old")  # as a kill mid-swap leaves it
    torch.manual_seed(99)  # the RNG of a new process, not the one the first run left
    summary = ToyRun(ToyConfig(steps=256), out, progress=False).run(resume=True)
    rows = list(csv.DictReader((out / "metrics.csv").open()))
    assert summary["steps"] == 256 and [int(r["step"]) for r in rows] == [64, 128, 192, 256]
    assert rows[:2] == first  # the first two evaluations kept, not trained again
    assert not (out / ".checkpoint.old").exists()
    # the two after the resume, and the final weights, are an uninterrupted 256-step run's
    # (mutations tried: the old checkpoint's torch RNG state not restored; its weights
    # replaced by a fresh model's: each fails here, and passed before)
    ToyRun(ToyConfig(steps=256), tmp_path / "whole", progress=False).run()
    whole = list(csv.DictReader((tmp_path / "whole" / "metrics.csv").open()))

    def scores(table):
        return [
            {k: v for k, v in r.items() if k not in ("wall_seconds", "steps_per_second")}
            for r in table
        ]

    assert scores(rows) == scores(whole)
    from stable_baselines3 import PPO

    weights = [PPO.load(run / "model.zip").policy.state_dict() for run in (out, tmp_path / "whole")]
    assert all(torch.equal(weights[0][k], weights[1][k]) for k in weights[1])


def test_a_resumed_run_removes_the_half_written_files_of_the_killed_one(tmp_path):
    """A SIGKILL during an atomic write leaves its temporary file (".metrics.csv.<8>.csv", seen
    in tests/test_resume.py's nav run); the resumed run deletes those and nothing else."""
    import tempfile

    from seqreward.io import remove_partial_writes
    from toy_env import ToyConfig, ToyRun

    out = tmp_path / "run"
    ToyRun(ToyConfig(steps=128), out, progress=False).run()
    partials = []
    for name in ("metrics.csv", "summary.json", "policy.gif"):
        fd, path = tempfile.mkstemp(dir=out, prefix=f".{name}.", suffix=Path(name).suffix)
        os.write(fd, b"half")
        os.close(fd)
        partials.append(Path(path))
    kept = [out / ".notes", out / ".metrics.csv", out / ".x.abcdefgh.csv"]  # not mkstemp's
    for path in kept:
        path.write_text("user's")
    (out / ".tb.abcdefgh").mkdir()  # a folder is never removed
    before = {p.name for p in out.iterdir()}
    ToyRun(ToyConfig(steps=192), out, progress=False).run(resume=True)
    assert not any(p.exists() for p in partials)
    assert all(p.read_text() == "user's" for p in kept) and (out / ".tb.abcdefgh").is_dir()
    assert before - {p.name for p in out.iterdir()} == {p.name for p in partials}
    assert remove_partial_writes(out) == []


def test_an_atomic_write_reaches_the_disk_before_its_rename_and_the_rename_after(
    tmp_path, monkeypatch
):
    """atomic_write fsyncs the complete temporary file, then renames it, then fsyncs the
    folder: a power loss leaves the old file or the new one, never an empty one. Each fsync is
    read back by what its descriptor names (Linux's /proc/self/fd)."""
    import sys

    from seqreward import io

    if not sys.platform.startswith("linux"):
        pytest.skip("reads descriptors' paths from /proc")
    synced = []
    real_fsync = os.fsync

    def fsync(fd):
        name = os.readlink(f"/proc/self/fd/{fd}")
        synced.append((name, Path(name).read_text() if Path(name).is_file() else None))
        real_fsync(fd)

    monkeypatch.setattr(io.os, "fsync", fsync)
    target = tmp_path / "summary.json"
    io.write_json(target, {"final_success": 0.5})
    (tmp, content), (folder, _) = synced
    assert Path(tmp).parent == tmp_path and Path(tmp).name.startswith(".summary.json.")
    assert content == target.read_text() and '"final_success": 0.5' in content
    assert Path(folder) == tmp_path and not Path(tmp).exists()


def test_retraining_a_runs_prefix_reproduces_its_evaluations_and_names_a_changed_one(
    tmp_path, capsys
):
    import importlib.util

    from toy_env import ToyConfig, ToyRun

    path = Path(__file__).resolve().parents[1] / "scripts" / "retrain-prefix.py"
    spec = importlib.util.spec_from_file_location("retrain_prefix", path)
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    record = tmp_path / "record"
    ToyRun(ToyConfig(steps=256), record, progress=False).run()
    commit = json.loads((record / "config.json").read_text())["versions"]["seqreward_commit"]
    head = subprocess.run(
        ["git", "-C", str(path.parent), "rev-parse", "HEAD"], capture_output=True, text=True
    ).stdout.strip()
    assert commit.removesuffix("+dirty") == head  # the record names the code that wrote it
    assert script.main([str(record), "--steps", "128", "--out", str(tmp_path / "a")]) == 0
    assert capsys.readouterr().out.splitlines()[-2:] == ["step 64: same", "step 128: same"]
    lines = (record / "metrics.csv").read_text().splitlines()
    lines[2] = lines[2].replace(",", ",9", 1)  # the record's second evaluation changed
    (record / "metrics.csv").write_text("\n".join(lines) + "\n")
    assert script.main([str(record), "--steps", "128", "--out", str(tmp_path / "b")]) == 1
    assert capsys.readouterr().out.splitlines()[-1] == "step 128: differs"


def test_a_failing_run_fails_the_sweep_after_the_others_and_a_rerun_retrains_only_it(
    tmp_path, monkeypatch
):
    """With one worker the runs train in the sweep's process (the test's patch reaches them),
    the failure passing to the next run; with two, in a pool (the patch does not)."""
    from seqreward.experiments.sweep import FAILED_FILE, Sweep, SweepFailed, run_sweep
    from toy_env import ToyRun

    trained_in = []
    setup = ToyRun.setup
    monkeypatch.setattr(ToyRun, "setup", lambda self: (trained_in.append(os.getpid()), setup(self)))
    sweep = Sweep(env="toy", tasks=("walk", "broken"), rewards=("ot",), seeds=(0,), steps=64)
    out = tmp_path / "sweep"
    with pytest.raises(SweepFailed, match=r"1 of 2 runs failed:\n.*broken/ot/seed0") as failed:
        run_sweep(sweep, out, workers=1, progress=False)  # the sweep goes on after it
    assert trained_in == [os.getpid()] * 2
    statuses = {r.run.task: r.status for r in failed.value.results}
    assert statuses == {"walk": "trained", "broken": "failed"}  # the other run finished
    broken = out / "runs" / "broken" / "ot" / "seed0"
    assert "RuntimeError: the broken task's run fails" in (broken / FAILED_FILE).read_text()
    assert (out / "runs" / "walk" / "ot" / "seed0" / "summary.json").is_file()
    walk_mtime = (out / "runs" / "walk" / "ot" / "seed0" / "summary.json").stat().st_mtime_ns

    (broken / "fixed").write_text("")  # the cause fixed: the same command again
    results = run_sweep(sweep, out, workers=2, progress=False)
    assert {r.run.task: r.status for r in results} == {"walk": "skipped", "broken": "trained"}
    assert len(trained_in) == 2  # the rerun trained in a pool's worker
    assert not (broken / FAILED_FILE).exists() and (broken / "summary.json").is_file()
    assert (
        out / "runs" / "walk" / "ot" / "seed0" / "summary.json"
    ).stat().st_mtime_ns == walk_mtime


def test_a_run_that_fails_closes_its_envs(tmp_path, monkeypatch):
    """A run that raises mid-training (fail-once: after its first checkpoint) closes its vector
    env on the way out: a sweep of one worker trains its next run in the same process, and a
    Meta-World run's env processes would otherwise outlive the failed run. (Mutation tried: the
    close moved back after the summary: fails here.)"""
    from toy_env import ToyConfig, ToyRun

    closed = []
    make_venv = ToyRun.make_venv

    def recorded(self):
        venv = make_venv(self)
        close = venv.close
        venv.close = lambda: (closed.append(True), close())[1]
        return venv

    monkeypatch.setattr(ToyRun, "make_venv", recorded)
    run = ToyRun(ToyConfig(task="fail-once", reward="ot", steps=192), tmp_path, progress=False)
    with pytest.raises(RuntimeError, match="fail-once task's run fails"):
        run.run()
    assert closed == [True]
    ToyRun(ToyConfig(task="fail-once", reward="ot", steps=192), tmp_path, progress=False).run(
        resume=True
    )
    assert closed == [True, True]  # once per run, finished or not


def test_a_second_sweep_on_the_same_folder_is_refused_while_the_first_holds_its_lock(tmp_path):
    import fcntl

    from seqreward.experiments.sweep import Sweep, run_sweep

    sweep = Sweep(env="toy", tasks=("walk",), rewards=("ot",), seeds=(0,), steps=64)
    out = tmp_path / "sweep"
    out.mkdir()
    with (out / ".sweep.lock").open("w") as held:  # as a running sweep holds it
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        with pytest.raises(ValueError, match="another sweep is writing to"):
            run_sweep(sweep, out, workers=1, progress=False)
        assert not (out / "runs").exists()  # refused before anything was trained
    assert [r.status for r in run_sweep(sweep, out, workers=1, progress=False)] == ["trained"]


@pytest.mark.slow
def test_ray_retries_a_dead_worker_and_the_retry_resumes_from_its_checkpoint(tmp_path, monkeypatch):
    pytest.importorskip("ray")
    from pathlib import Path

    from seqreward.experiments.sweep import Sweep, run_sweep
    from toy_env import ToyConfig, ToyRun

    tests = str(Path(__file__).parent)  # Ray's workers import toy_env (the configs' module)
    monkeypatch.setenv(
        "PYTHONPATH", os.pathsep.join(filter(None, [tests, os.getenv("PYTHONPATH")]))
    )
    sweep = Sweep(env="toy", tasks=("crash-once",), rewards=("ot",), seeds=(0,), steps=192)
    (result,) = run_sweep(sweep, tmp_path / "sweep", backend="ray", workers=1, progress=False)
    run = tmp_path / "sweep" / "runs" / "crash-once" / "ot" / "seed0"
    assert result.status == "trained" and result.summary["steps"] == 192
    assert (run / "crashed").read_text() == "64"  # the first attempt died after 64 steps
    whole = tmp_path / "whole"
    whole.mkdir()
    (whole / "crashed").write_text("")  # this one is not to crash
    ToyRun(ToyConfig(task="crash-once", reward="ot", steps=192), whole, progress=False).run()
    strip = ("wall_seconds", "steps_per_second")
    rows = [
        [{k: v for k, v in r.items() if k not in strip} for r in csv.DictReader(p.open())]
        for p in (run / "metrics.csv", whole / "metrics.csv")
    ]
    assert rows[0] == rows[1]  # the retry went on from 64 steps to the uninterrupted result


def test_a_record_without_its_env_is_read_as_the_built_in_env_it_predates():
    """config.json files older than the registry have no "env": only nav and humanoid wrote
    them, so the toy env (registered first here, with the same task field) never claims one."""
    import dataclasses

    from seqreward.envs.humanoid.run import HumanoidConfig
    from seqreward.envs.nav.run import NavConfig
    from seqreward.registry import find_env_for_config

    assert get_env("toy").task_field == "task" == get_env("humanoid").task_field
    humanoid = {"config": dataclasses.asdict(HumanoidConfig(task="left-arm-out"))}
    assert find_env_for_config(humanoid).name == "humanoid"
    assert find_env_for_config({"config": dataclasses.asdict(NavConfig())}).name == "nav"
