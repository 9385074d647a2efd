"""`seqreward sweep`: validation before launch, skip/resume, the Ray backend, figure 6 on top."""

import csv
import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from seqreward.cli import main
from seqreward.errors import UsageError
from seqreward.experiments.sweep import (
    FAILED_FILE,
    Sweep,
    SweepFailed,
    load_sweep,
    plan_sweep,
    records_folder,
    run_path,
    run_sweep,
    sweep_from_mapping,
)

REPO = Path(__file__).resolve().parents[1]
TINY = {
    "env": "nav",
    "tasks": ["variable-pace"],
    "rewards": ["sdtw+", "ot"],
    "seeds": [3],
    "steps": 320,
    "eval_every": 64,
}


def metrics_without_wall_time(run: Path) -> list[str]:
    lines = (run / "metrics.csv").read_text().splitlines()
    assert lines[0].endswith(",wall_seconds,steps_per_second")
    return [line.rsplit(",", 2)[0] for line in lines]


def sweep_cli(*args, **kwargs):
    return subprocess.run(
        [sys.executable, "-m", "seqreward.cli", "sweep", *args],
        capture_output=True,
        text=True,
        **kwargs,
    )


@pytest.fixture(scope="session")  # session: xdist interleaves modules, a module fixture reruns
def local_sweep(tmp_path_factory):
    """Two nav runs trained by the local backend with one worker: one after the other, in this
    process (a pool's process starts torch, ~5 s of CPU; tests/test_registry.py trains in a
    pool of two): (sweep, out, results)."""
    out = tmp_path_factory.mktemp("local")
    sweep = sweep_from_mapping(TINY)
    results = run_sweep(sweep, out, workers=1, progress=False)
    return sweep, out, results


# -- validation ------------------------------------------------------------------------------


def test_unknown_key_names_the_key_and_the_valid_ones():
    with pytest.raises(ValueError) as error:
        sweep_from_mapping({**TINY, "ent_coeff": 0.1})
    message = str(error.value)
    assert "'ent_coeff'" in message and "did you mean 'ent_coef'" in message
    for valid in ("tasks", "rewards", "seeds", "steps", "algo", "ent_coef", "n_envs"):
        assert valid in message
    with pytest.raises(ValueError, match="'reward' is set by the sweep itself; use 'rewards'"):
        sweep_from_mapping({**TINY, "reward": "ot"})
    with pytest.raises(ValueError, match="missing sweep key"):
        sweep_from_mapping({"env": "nav", "tasks": ["constant-pace"]})
    with pytest.raises(ValueError, match="ent_coef='high' has the wrong type"):
        sweep_from_mapping({**TINY, "ent_coef": "high"})
    with pytest.raises(ValueError, match="algo 'sac' is not available for env nav"):
        sweep_from_mapping({**TINY, "algo": "sac"})
    with pytest.raises(ValueError, match=r"grid: \{algo: \[dqn\]\}"):  # nav's DQN: the way
        sweep_from_mapping({**TINY, "algo": "dqn"})
    assert sweep_from_mapping({**TINY, "grid": {"algo": ["dqn"]}}).grid == {"algo": ["dqn"]}
    humanoid = {**TINY, "env": "humanoid", "tasks": ["left-arm-out"], "algo": ["sac", "crossq"]}
    sweep = sweep_from_mapping({**humanoid, "crossq_critic_width": 128})
    assert sweep.algos == ("sac", "crossq") and sweep.options["crossq_critic_width"] == 128
    with pytest.raises(ValueError, match="'ent_coef'"):  # a nav option is unknown to humanoid
        sweep_from_mapping({**humanoid, "ent_coef": 0.1})


def test_every_config_is_validated_before_anything_starts(tmp_path):
    bad_reward = sweep_from_mapping({**TINY, "rewards": ["sdtw+", "sdtw++"]})
    with pytest.raises(ValueError, match="unknown reward 'sdtw\\+\\+'"):
        run_sweep(bad_reward, tmp_path / "a", progress=False)
    assert not (tmp_path / "a").exists()
    bad_task = sweep_from_mapping({**TINY, "env": "humanoid", "tasks": ["left-arm-sideways"]})
    with pytest.raises(ValueError, match="no demo 'left-arm-sideways'"):
        plan_sweep(bad_task, tmp_path / "b")
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({**TINY, "n_env": 4}))
    result = sweep_cli(str(path), "--out", str(tmp_path / "c"))
    assert result.returncode == 2 and "unknown sweep key 'n_env'" in result.stderr
    assert not (tmp_path / "c").exists()


def test_per_reward_fields_set_one_rewards_runs_over_the_options(tmp_path):
    data = {**TINY, "env": "humanoid", "tasks": ["left-arm-up"], "steps": 4000, "reward_scale": 2.0}
    data["per_reward"] = {"ot": {"reward_scale": 0.3, "transform": "linear"}}
    sweep = sweep_from_mapping(data)
    runs = {run.reward: run for run in sweep.runs(tmp_path)}
    assert (runs["ot"].config.reward_scale, runs["ot"].config.transform) == (0.3, "linear")
    assert (runs["sdtw+"].config.reward_scale, runs["sdtw+"].config.transform) == (2.0, "exp")
    assert runs["ot"].path == run_path(tmp_path, "humanoid", "left-arm-up", "ot", "sac", 3)
    assert sweep_from_mapping(json.loads(json.dumps(sweep.to_dict()))) == sweep
    bad = {
        "per_reward names reward 'dtw', which is not in rewards": {"dtw": {"reward_scale": 1.0}},
        "per_reward\\['ot'\\]: unknown sweep key 'reward_scle'": {"ot": {"reward_scle": 1.0}},
        "reward_scale=.a. has the wrong type": {"ot": {"reward_scale": "a"}},
        "per_reward\\['ot'\\] must map config fields to values": {"ot": 0.3},
    }
    for message, per_reward in bad.items():
        with pytest.raises(ValueError, match=message):
            sweep_from_mapping({**data, "per_reward": per_reward})
    with pytest.raises(ValueError, match="both a grid field and a per_reward field"):
        no_option = {k: v for k, v in data.items() if k != "reward_scale"}
        sweep_from_mapping({**no_option, "grid": {"reward_scale": [0.1, 0.2]}})


def test_bad_resources_and_bad_run_configs_name_the_key_the_file_and_the_run(tmp_path):
    """cpus_per_run/gpus_per_run that are no number are refused naming the key (before: a bare
    float() error without it, or a TypeError); a config a run's fields build wrongly names the
    sweep file and the run; steps in a grid says to set the top-level key. Mutations tried:
    float() back on cpus_per_run; the run's config built without its try/except; the old
    "use 'steps' instead" message: each fails here."""
    for key, value in (("cpus_per_run", "two"), ("cpus_per_run", [1]), ("gpus_per_run", True)):
        with pytest.raises(ValueError) as error:
            sweep_from_mapping({**TINY, key: value}, source="x.yaml")
        unit = key[:3].upper()
        assert str(error.value) == (
            f"x.yaml: {key} must be a number (the {unit}s one run needs, e.g. {key}: 1 or 0.5), "
            f"got {value!r}."
        )
    path = tmp_path / "lr.yaml"
    path.write_text(yaml.safe_dump({**TINY, "per_reward": {"ot": {"learning_rate": -1.0}}}))
    sweep = load_sweep(path)
    with pytest.raises(UsageError) as error:
        plan_sweep(sweep, tmp_path / "out")
    assert str(error.value) == (
        f"{path}: run (task=variable-pace, reward=ot, seed=3): learning_rate must be > 0, got -1.0."
    )
    with pytest.raises(ValueError) as error:
        sweep_from_mapping({**TINY, "grid": {"steps": [320, 640]}}, source="x.yaml")
    assert "set the top-level 'steps' key" in str(error.value)
    assert "use 'steps'" not in str(error.value)


def test_a_corrupt_or_incomplete_run_record_is_named_before_anything_starts(tmp_path):
    """A truncated summary.json or config.json (a killed process, a full disk) and a config.json
    without its config stop the sweep with one error naming the file (before: a bare
    JSONDecodeError or KeyError). Mutations tried: run_status reading with json.loads again;
    the required 'config' key dropped: each fails here."""
    sweep = sweep_from_mapping({**TINY, "rewards": ["ot"]})
    (run,) = sweep.runs(tmp_path)
    run.path.mkdir(parents=True)
    record = {"config": json.loads(json.dumps(dataclasses.asdict(run.config)))}
    for name, text, message in (
        ("summary.json", '{"steps": 3', "not valid JSON"),
        ("config.json", '{"config": {"seed"', "not valid JSON"),
        ("config.json", json.dumps({"env": "nav"}), "no 'config' key"),
    ):
        (run.path / "config.json").write_text(json.dumps(record))
        (run.path / name).write_text(text)
        with pytest.raises(UsageError) as error:
            plan_sweep(sweep, tmp_path)
        assert str(error.value).startswith(f"{run.path / name}: {message}"), error.value
        assert str(error.value).endswith("; delete it or rerun the run.")
        (run.path / "summary.json").unlink(missing_ok=True)
    (run.path / "config.json").write_text(json.dumps(record))
    assert [s for _, s in plan_sweep(sweep, tmp_path)] == ["new"]  # a sound record: read


def test_shipped_experiment_files_are_valid(tmp_path):
    sizes = {
        "nav.yaml": 140,
        "humanoid.yaml": 288,
        "humanoid-cpu.yaml": 72,
        "visual-cpu.yaml": 18,
        "visual-cpu-confidence.yaml": 6,
        "visual-front-top.yaml": 18,
        "visual-front-top-confidence.yaml": 3,
        "visual-front-top-seeds.yaml": 12,
        "visual-front-top-gated.yaml": 3,
        "humanoid-control.yaml": 6,
        "humanoid-500k.yaml": 24,
        "metaworld-tuning.yaml": 12,
        "metaworld-tuning-tot.yaml": 3,
        "metaworld-tuning-sdtw.yaml": 3,
        "metaworld-tuning-nearest.yaml": 3,
        "metaworld-nearest.yaml": 12,
        "metaworld-aligned-nearest.yaml": 6,
        "metaworld-pilot.yaml": 4,
        "metaworld-cpu.yaml": 150,
        "metaworld-aligned.yaml": 30,
        "metaworld-aligned-orca-tau.yaml": 12,
        "metaworld-orca-tot.yaml": 12,
        "metaworld-orca-learner.yaml": 6,
        "metaworld-budget-env.yaml": 30,
        "metaworld-budget-0.5.yaml": 36,
        "metaworld-budget-1.0.yaml": 12,
        "metaworld-budget-tot.yaml": 6,
        "metaworld-budget-aligned.yaml": 12,
        "metaworld-fifty.yaml": 64,
        "metaworld-fifty-auto.yaml": 10,
    }
    shipped = {path.name for path in (REPO / "experiments").glob("*.yaml")}
    assert shipped == set(sizes), "a sweep file is missing here: add it with its run count"
    for name, n_runs in sizes.items():
        sweep = load_sweep(REPO / "experiments" / name)
        runs = sweep.runs(tmp_path)
        assert len(runs) == n_runs, name
    # Meta-World's tuning: every reward gets three values of its temperature on the same task,
    # demo, seed and budget; only the tuned field (and the reward) tells two runs apart
    tuning = load_sweep(REPO / "experiments" / "metaworld-tuning.yaml").runs(tmp_path)
    tuning += load_sweep(REPO / "experiments" / "metaworld-tuning-tot.yaml").runs(tmp_path)
    nearest = load_sweep(REPO / "experiments" / "metaworld-tuning-nearest.yaml").runs(tmp_path)
    gamma = load_sweep(REPO / "experiments" / "metaworld-tuning-sdtw.yaml").runs(tmp_path)
    tuned: dict[str, set] = {}
    common = []
    for run in tuning:
        config = dataclasses.asdict(run.config)
        value = config.pop("tau_reward"), json.dumps(config.pop("reward_options"))
        tuned.setdefault(config.pop("reward"), set()).add(value)
        common.append(config)
    assert all(config == common[0] for config in common)
    assert set(tuned) == set(load_sweep(REPO / "experiments" / "metaworld-cpu.yaml").rewards)
    assert all(len(values) == 3 for values in tuned.values())
    # the nearest-frame baseline's tuning: the same setting, the exp transform's three values
    for run in nearest:
        config = dataclasses.asdict(run.config)
        assert config.pop("reward") == "nearest"
        config.pop("tau_reward")
        config.pop("reward_options")
        assert config == common[0]
    assert {run.config.tau_reward for run in nearest} == {0.03, 0.1, 0.3}
    # the nearest-frame comparison runs are the comparisons' OT runs with the reward swapped
    # (OT: the same untuned default tau_reward), misaligned and aligned
    for name, of in (
        ("metaworld-nearest", "metaworld-cpu"),
        ("metaworld-aligned-nearest", "metaworld-aligned"),
    ):
        ot = {
            (r.task, r.seed): dataclasses.asdict(r.config)
            for r in load_sweep(REPO / "experiments" / f"{of}.yaml").runs(tmp_path)
            if r.reward == "ot"
        }
        for run in load_sweep(REPO / "experiments" / f"{name}.yaml").runs(tmp_path):
            assert {**dataclasses.asdict(run.config), "reward": "ot"} == ot[run.task, run.seed]
    for run in gamma:  # SDTW+'s own temperature, on the same setting
        config = dataclasses.asdict(run.config)
        assert set(config.pop("reward_options")) == {"gamma"}
        assert {**config, "reward": "-"} == {**common[0], "reward": "-", "tau_reward": 0.1}
    cpu = load_sweep(REPO / "experiments" / "humanoid-cpu.yaml")
    assert cpu.algos == ("crossq",) and cpu.options["crossq_critic_width"] == 256
    from seqreward.envs.humanoid.env import load_tasks

    assert set(cpu.tasks) == set(load_tasks()) and len(cpu.seeds) == 3  # all six tasks
    assert cpu.rewards == ("sdtw+", "sdtw", "dtw+", "ot") and cpu.steps == 100_000
    assert cpu.options.get("distance", "state") == "state"
    assert load_sweep(REPO / "experiments" / "humanoid.yaml").algos == ("sac",)
    # the video sweeps name the shipped encoder they ran on, so a new default changes none
    for name, encoder in (("visual-cpu", "front"), ("visual-front-top", "front+top")):
        assert load_sweep(REPO / "experiments" / f"{name}.yaml").options["encoder"] == encoder
    # the extra seeds pool with visual-front-top's runs: each config differs in the seed alone
    three = {
        (r.task, r.reward): dataclasses.asdict(r.config)
        for r in load_sweep(REPO / "experiments" / "visual-front-top.yaml").runs(tmp_path)
    }
    for run in load_sweep(REPO / "experiments" / "visual-front-top-seeds.yaml").runs(tmp_path):
        config = dataclasses.asdict(run.config)
        assert run.seed not in (9, 1, 2)
        assert {**config, "seed": 0} == {**three[(run.task, run.reward)], "seed": 0}
    # the gated-bonus runs are visual-front-top's SDTW+ runs but for the gate
    for run in load_sweep(REPO / "experiments" / "visual-front-top-gated.yaml").runs(tmp_path):
        config = dataclasses.asdict(run.config)
        assert config["reward_options"] == {"bonus_gate": True}
        paper = {**three[(run.task, run.reward)], "seed": run.seed}
        assert {**config, "reward_options": {}} == paper


def test_the_metaworld_sweeps_use_the_tuned_value_of_each_reward(tmp_path):
    """The tuning table (docs/metaworld/tuning.csv, rendered from the committed tuning runs)
    chose one value per reward; every later Meta-World sweep runs each reward with it."""
    chosen = {
        r["method"]: (r["tuned"], r["value"])
        for r in csv.DictReader((REPO / "docs" / "metaworld" / "tuning.csv").open())
        if r["chosen"] == "yes"
    }
    assert set(chosen) == {"sdtw+", "orca", "temporal-ot", "ot", "dtw", "nearest"}
    for name in ("pilot", "cpu", "aligned", "orca-tot", "nearest", "aligned-nearest"):
        for run in load_sweep(REPO / "experiments" / f"metaworld-{name}.yaml").runs(tmp_path):
            field, value = chosen[run.reward]
            config = dataclasses.asdict(run.config)
            if field == "reward_options":
                shown = ", ".join(f"{k}={v}" for k, v in config["reward_options"].items())
                assert (shown, config["tau_reward"]) == (value, 0.1), (name, run.reward)
            else:
                assert (config[field], config["reward_options"]) == (float(value), {}), name


def test_the_committed_records_are_what_their_sweep_files_ask_for():
    """Each shipped sweep file names its records (``--out results/...`` in its header); every
    committed run there is a run of that file with that file's config (plan_sweep refuses a
    directory holding another config), so rerunning the file skips them and its tables follow
    from them. A sweep still in progress has recorded and new runs, never others."""
    checked = []
    for path in sorted((REPO / "experiments").glob("*.yaml")):
        named = records_folder(path)
        if named is None or not (REPO / named / "runs").is_dir():
            continue
        out = REPO / named
        checked.append(named)
        statuses = [status for _, status in plan_sweep(load_sweep(path), out)]
        # (a sub-sweep nested beside out/runs, e.g. out/temporal-ot/runs, is its own file's)
        recorded = len(list((out / "runs").rglob("summary.json")))
        assert statuses.count("done") == recorded, path.name
        assert set(statuses) <= {"done", "new"}, path.name
    assert len(set(checked)) == len(checked) >= 10, checked  # one file per records folder


# -- training, skipping, resuming ------------------------------------------------------------


def test_sweep_trains_every_run_and_a_rerun_trains_nothing(local_sweep):
    sweep, out, results = local_sweep
    assert [r.status for r in results] == ["trained", "trained"]
    paths = [run_path(out, "nav", "variable-pace", m, "ppo", 3) for m in ("sdtw+", "ot")]
    assert [r.run.path for r in results] == paths
    for path in paths:
        summary = json.loads((path / "summary.json").read_text())
        assert summary["steps"] == 320 and summary["seed"] == 3
    assert json.loads((out / "sweep.json").read_text())["rewards"] == ["sdtw+", "ot"]
    mtimes = [(p / "summary.json").stat().st_mtime_ns for p in paths]
    again = run_sweep(sweep, out, workers=2, progress=False)
    assert [r.status for r in again] == ["skipped", "skipped"]
    assert [(p / "summary.json").stat().st_mtime_ns for p in paths] == mtimes
    assert again[0].summary["final_success"] == results[0].summary["final_success"]


def test_a_half_written_run_is_trained_again_identically(local_sweep, tmp_path):
    sweep, out, _ = local_sweep
    half = tmp_path / "half"
    done = run_path(out, "nav", "variable-pace", "ot", "ppo", 3)
    interrupted = run_path(half, "nav", "variable-pace", "sdtw+", "ppo", 3)
    finished = run_path(half, "nav", "variable-pace", "ot", "ppo", 3)
    # an interrupted run: its config and some TensorBoard events, no summary
    (interrupted / "tb" / "ppo_1").mkdir(parents=True)
    (interrupted / "tb" / "ppo_1" / "events.out.tfevents.0").write_bytes(b"partial")
    source = run_path(out, "nav", "variable-pace", "sdtw+", "ppo", 3)
    (interrupted / "config.json").write_text((source / "config.json").read_text())
    # a finished run: copied over, must not be touched
    finished.mkdir(parents=True)
    for name in ("config.json", "metrics.csv", "summary.json"):
        (finished / name).write_bytes((done / name).read_bytes())
    mtime = (finished / "summary.json").stat().st_mtime_ns

    assert [s for _, s in plan_sweep(sweep, half)] == ["new", "done"]
    results = run_sweep(sweep, half, workers=1, progress=False)
    assert [r.status for r in results] == ["trained", "skipped"]
    assert (finished / "summary.json").stat().st_mtime_ns == mtime
    assert metrics_without_wall_time(interrupted) == metrics_without_wall_time(source)
    assert [p.name for p in (interrupted / "tb").iterdir()] == ["ppo_1"]  # stale events gone
    assert b"partial" not in next((interrupted / "tb" / "ppo_1").iterdir()).read_bytes()


def test_a_run_directory_with_another_config_is_refused(local_sweep):
    sweep, out, _ = local_sweep
    changed = Sweep(**{**sweep.__dict__, "options": {**sweep.options, "ent_coef": 0.05}})
    with pytest.raises(ValueError, match=r"ent_coef=0\.25, but the sweep asks for ent_coef=0\.05"):
        plan_sweep(changed, out)


def toy_source_line(text: str) -> int:
    """The line of tests/toy_env.py that holds ``text`` (once)."""
    lines = (REPO / "tests" / "toy_env.py").read_text().splitlines()
    (number,) = [k + 1 for k, line in enumerate(lines) if text in line]
    return number


@pytest.mark.parametrize("workers", [1, 2])
def test_a_failed_runs_whole_traceback_is_in_its_failed_txt(tmp_path, workers):
    """A run that raises in setup (the toy env's broken task): its failed.txt holds the whole
    traceback down to the raising line of toy_env.py, in this process (one worker) and from a
    pool's worker (its traceback the error's __cause__), and the sweep's error names that
    file. Mutations tried: failed.txt back to "Type: message" (both fail);
    traceback.format_exception(..., chain=False) (the pool's case fails: its frames are the
    worker's)."""
    import toy_env  # noqa: F401 (registers the toy env)

    sweep = Sweep(env="toy", tasks=("broken",), rewards=("ot",), seeds=(0,), steps=64)
    with pytest.raises(SweepFailed) as failed:
        run_sweep(sweep, tmp_path, workers=workers, progress=False)
    path = tmp_path / "runs" / "broken" / "ot" / "seed0"
    line = toy_source_line('raise RuntimeError("the broken task\'s run fails")')
    text = (path / FAILED_FILE).read_text()
    assert f'toy_env.py", line {line}, in setup' in text
    assert text.endswith("RuntimeError: the broken task's run fails\n")
    if workers == 1:
        assert text.startswith("Traceback (most recent call last):\n")
    else:  # the worker's traceback, then the error the pool re-raised here
        assert text.startswith('concurrent.futures.process._RemoteTraceback: \n"""\nTraceback')
        assert "The above exception was the direct cause of the following exception" in text
    (result,) = failed.value.results
    assert result.error + "\n" == text
    assert (
        f"  {path}: RuntimeError: the broken task's run fails (traceback: {path / FAILED_FILE})"
        in str(failed.value).splitlines()
    )


def test_a_relative_out_is_made_absolute_before_the_runs_are_planned(tmp_path):
    """A cluster's workers resolve a relative path against their own working directory: every
    run's path (what a worker is sent) is absolute, under this directory's ``rel``. (Mutation
    tried: ``Path(out)`` as before: the run's path is relative and this fails.)"""
    import toy_env  # noqa: F401 (registers the toy env)

    sweep = Sweep(env="toy", tasks=("broken",), rewards=("ot",), seeds=(0,), steps=64)
    with pytest.raises(SweepFailed) as failed:  # broken fails in setup: nothing to train
        run_sweep(sweep, "rel", workers=1, progress=False)
    (result,) = failed.value.results
    assert result.run.path == Path.cwd() / "rel" / "runs" / "broken" / "ot" / "seed0"
    assert (Path.cwd() / "rel" / "sweep.json").is_file()


def test_a_run_killed_between_the_checkpoint_swaps_renames_resumes(tmp_path):
    """Killed after ``checkpoint -> .checkpoint.old`` and before ``.checkpoint.tmp ->
    checkpoint``, a run holds only ``.checkpoint.old``; Run.run(resume=True) takes it back, so
    the sweep resumes the run from it (its first evaluation row kept byte for byte, wall time
    included) rather than training it from 0 and then deleting that checkpoint. (Mutation
    tried: run_status looking at checkpoint/ alone: the run is "new", trained again, and this
    fails.)"""
    import toy_env  # noqa: F401 (registers the toy env)

    sweep = Sweep(
        env="toy",
        tasks=("fail-once",),  # raises after its first checkpoint (64 steps), once
        rewards=("ot",),
        seeds=(0,),
        steps=128,
        options={"eval_every": 64, "checkpoint_every": 64},
    )
    with pytest.raises(SweepFailed):
        run_sweep(sweep, tmp_path, workers=1, progress=False)
    path = tmp_path / "runs" / "fail-once" / "ot" / "seed0"
    first_row = (path / "metrics.csv").read_text().splitlines()[1]
    (path / "checkpoint").rename(path / ".checkpoint.old")  # the swap's first rename alone
    assert [s for _, s in plan_sweep(sweep, tmp_path)] == ["resume"]
    (result,) = run_sweep(sweep, tmp_path, workers=1, progress=False)
    assert result.status == "resumed" and result.summary["steps"] == 128
    rows = (path / "metrics.csv").read_text().splitlines()
    assert rows[1] == first_row and [r.split(",")[0] for r in rows[1:]] == ["64", "128"]
    assert not (path / ".checkpoint.old").exists()


KILLED = {**TINY, "steps": 960, "eval_every": 320, "checkpoint_every": 320}  # 15 rollouts


@pytest.fixture(scope="session")
def uninterrupted_sweep(tmp_path_factory) -> Path:
    """The runs of the sweep the killed-sweep tests are killed in, each trained to its end
    without a stop by what a pool worker runs, in this process (a worker process of its own
    costs ~5 s of CPU to start torch)."""
    from seqreward.experiments.sweep.worker import execute_run

    out = tmp_path_factory.mktemp("uninterrupted")
    for run in sweep_from_mapping(KILLED).runs(out):
        execute_run(run)
    return out


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["local", "ray"])
def test_killed_sweep_resumes_without_repeating_finished_runs(
    tmp_path, backend, uninterrupted_sweep, capsys
):
    """SIGKILL to the sweep's whole process group (the driver, which trains with one worker;
    with Ray its local cluster too) once the first run is recorded and the second has
    checkpointed; the same command (in this process) on the same backend skips the first,
    resumes the second, and both end as an uninterrupted
    sweep of the local backend does (so Ray's runs equal the local backend's too): the same
    evaluations, files and final weights, bit for bit (this is the nav PPO kill-and-resume
    test; tests/test_resume.py holds the off-policy envs')."""
    if backend == "ray":
        pytest.importorskip("ray")
    spec = KILLED
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(spec))
    out = tmp_path / "out"
    runs = [run_path(out, "nav", "variable-pace", m, "ppo", 3) for m in spec["rewards"]]
    args = [sys.executable, "-m", "seqreward.cli", "sweep", str(path), "--out", str(out)]
    args += ["--backend", backend]
    process = subprocess.Popen(
        [*args, "--workers", "1", "--no-progress"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
        preexec_fn=lambda: os.nice(10),  # the polling below keeps up with it
    )
    deadline = time.time() + 240
    checkpoint = runs[1] / "checkpoint" / "state.pkl"
    while time.time() < deadline and process.poll() is None:
        if (runs[0] / "summary.json").is_file() and checkpoint.is_file():
            break
        time.sleep(0.02)
    assert process.poll() is None, "the sweep ended before it could be killed"
    os.killpg(process.pid, signal.SIGKILL)  # the driver and its worker, mid-run
    process.wait()
    assert not (runs[1] / "summary.json").exists()
    first = (runs[0] / "summary.json").stat().st_mtime_ns

    capsys.readouterr()
    assert main(["sweep", str(path), "--out", str(out), "--backend", backend, "--no-progress"]) == 0
    printed = capsys.readouterr().out
    if backend == "local":
        assert "1 finished (skipped), 1 to resume from a checkpoint, 0 to train" in printed
        assert "1 skipped, 0 trained, 1 resumed" in printed
    else:  # the killed driver's Ray task may have gone on with the second run (its lock says
        # so) and finished or not by the time the sweep is planned again
        assert "0 to train" in printed and "0 trained" in printed
    assert (runs[0] / "summary.json").stat().st_mtime_ns == first
    # the killed and resumed sweep ends where an uninterrupted one does, run for run
    for run in runs:
        summary = json.loads((run / "summary.json").read_text())
        same = run_path(uninterrupted_sweep, "nav", "variable-pace", run.parent.name, "ppo", 3)
        assert summary["steps"] == KILLED["steps"]
        assert (
            summary["final_cells"] == json.loads((same / "summary.json").read_text())["final_cells"]
        )
        assert metrics_without_wall_time(run) == metrics_without_wall_time(same)
        # the same artefacts and, bit for bit, the same final policy (PPO's weights and
        # optimiser-free state dict): the resume lost nothing a finished run keeps
        assert run_files(run) == run_files(same)
        for x, y in zip(ppo_arrays(run), ppo_arrays(same), strict=True):
            np.testing.assert_array_equal(x, y)


def run_files(run: Path) -> list[str]:
    """A run directory's files, TensorBoard's event files left out (their names hold times)."""
    return sorted(str(p.relative_to(run)) for p in run.rglob("*") if "tb" not in p.parts)


def ppo_arrays(run: Path) -> list[np.ndarray]:
    from stable_baselines3 import PPO

    model = PPO.load(run / "model.zip", device="cpu")
    return [t.detach().numpy() for t in model.policy.state_dict().values()]


def _children(pid: int) -> list[int]:
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append(int(entry.name))
    return found


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_a_killed_driver_takes_its_pool_workers_with_it(tmp_path):
    """SIGKILL to the sweep's driver alone (not its process group): its training worker dies
    with it instead of training on unseen, and the run directory stops changing."""
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump({**KILLED, "steps": 64_000, "rewards": ["ot"]}))
    out = tmp_path / "out"
    run = run_path(out, "nav", "variable-pace", "ot", "ppo", 3)
    args = [sys.executable, "-m", "seqreward.cli", "sweep", str(path), "--out", str(out)]
    process = subprocess.Popen(  # one run: a pool of one (--workers 1 would train in-process)
        [*args, "--workers", "2", "--no-progress"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.time() + 240
    while time.time() < deadline and not (run / "metrics.csv").is_file():
        time.sleep(0.05)
    workers = [
        p for p in _children(process.pid) if "spawn_main" in Path(f"/proc/{p}/cmdline").read_text()
    ]
    assert workers and process.poll() is None, "no training worker seen"
    process.kill()  # the driver alone
    process.wait()
    time.sleep(2.0)
    alive = [
        p
        for p in workers
        if Path(f"/proc/{p}").exists()
        and "Z" not in Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()[0]
    ]
    for pid in alive:  # whatever the verdict, leave no trainer behind
        os.kill(pid, signal.SIGKILL)
    assert alive == [], "a pool worker outlived its sweep"
    before = sorted((p, p.stat().st_mtime_ns) for p in run.rglob("*") if p.is_file())
    time.sleep(1.5)
    assert sorted((p, p.stat().st_mtime_ns) for p in run.rglob("*") if p.is_file()) == before


def test_figure6_and_the_report_reuse_the_sweep(local_sweep):
    from seqreward.envs.nav.figure6 import paper_dir, run_figure6
    from seqreward.experiments.report import write_report

    sweep, out, _ = local_sweep
    mtimes = [(r.path / "summary.json").stat().st_mtime_ns for r in sweep.runs(out)]
    summaries = run_figure6(
        out,
        ["variable-pace"],
        ["sdtw+", "ot"],
        [3],
        steps=320,
        workers=1,
        options={"eval_every": 64},
    )
    assert [(s["setting"], s["reward"]) for s in summaries] == [
        ("default", "sdtw+"),
        ("default", "ot"),
        ("paper", "sdtw+"),
    ]
    assert [(r.path / "summary.json").stat().st_mtime_ns for r in sweep.runs(out)] == mtimes
    paper_config = json.loads(
        (
            run_path(paper_dir(out), "nav", "variable-pace", "sdtw+", "ppo", 3) / "config.json"
        ).read_text()
    )["config"]
    assert paper_config["observation"] == "release" and paper_config["ent_coef"] == 0.25
    for name in (
        "learning_curves.png",
        "trajectories.png",
        "results.csv",
        "results.md",
        "results_table.csv",
    ):
        assert (out / name).is_file()
    assert "| paper | sdtw+ |" in (out / "results.md").read_text()

    write_report(out, reps=100)
    page = (out / "report.html").read_text()
    assert page.count("data:image/gif;base64,") == 2  # both runs' policy.gif
    assert (out / "report_figures" / "trajectories_ppo.png").is_file()
    assert "2 finished run(s)" in (out / "report.md").read_text()


@pytest.mark.slow
def test_humanoid_sweep_resumes_from_the_checkpoint(tmp_path):
    """A humanoid run stopped after its first checkpoint continues from it, not from zero."""
    from seqreward.envs.humanoid import HumanoidRun

    spec = {
        "env": "humanoid",
        "tasks": ["left-arm-out"],
        "rewards": ["sdtw+"],
        "seeds": [4],
        "steps": 1920,
        "learning_starts": 960,
        "updates_per_step": 5 / 960,
        "eval_every": 960,
        "eval_episodes": 1,
        "checkpoint_every": 960,
    }
    sweep = sweep_from_mapping(spec)
    (run,) = sweep.runs(tmp_path)
    from dataclasses import replace

    assert run.config.eval_steps() == [960, 1920]

    HumanoidRun(replace(run.config, steps=960), run.path, progress=False).run()
    first = (run.path / "metrics.csv").read_text().splitlines()[1]
    (run.path / "summary.json").unlink()  # as if killed after the checkpoint at 960 steps

    assert [s for _, s in plan_sweep(sweep, tmp_path)] == ["resume"]
    (result,) = run_sweep(sweep, tmp_path, workers=1, progress=False)
    assert result.status == "resumed" and result.summary["steps"] == 1920
    lines = (run.path / "metrics.csv").read_text().splitlines()
    assert [int(line.split(",")[0]) for line in lines[1:]] == [960, 1920]
    assert lines[1] == first  # the first 960 steps were not trained again
    # every evaluation carries the standing-aware numbers and the varied-start column
    header = lines[0].split(",")
    for column in ("standing_success", "standing_fraction", "ends_standing", "varied_success"):
        assert column in header
    summary = result.summary
    rows = [dict(zip(header, line.split(","), strict=True)) for line in lines[1:]]
    # the summary's scores are the resumed metrics' rows: the last row, and the mean of all
    # (two evaluations: the last three are both)
    assert summary["final_success"] == float(rows[-1]["success"])
    assert summary["best_success"] == max(float(r["success"]) for r in rows)
    assert summary["final_standing_success"] == float(rows[-1]["standing_success"])
    assert summary["final_ends_standing"] == float(rows[-1]["ends_standing"])
    assert summary["last3_standing_success"] == pytest.approx(
        sum(float(r["standing_success"]) for r in rows) / len(rows)
    )
    assert summary["last3_success"] == pytest.approx(
        sum(float(r["success"]) for r in rows) / len(rows)  # two evaluations: both averaged
    )
    for r in rows:  # standing success counts only episodes that end standing
        assert float(r["standing_success"]) <= float(r["success"]) + 1e-12
        if float(r["ends_standing"]) == 0.0:
            assert float(r["standing_success"]) == 0.0


def test_a_run_being_trained_elsewhere_is_waited_for_then_read(tmp_path):
    """While another process holds a run's ``.run.lock`` (a worker that outlived a killed
    driver), ``execute_run`` waits; once it is released it takes the run's status again: here
    the other process finished the run meanwhile, so it is read, not trained a second time."""
    import fcntl
    import threading

    from seqreward.experiments.sweep import execute_run

    (run,) = sweep_from_mapping({**TINY, "rewards": ["ot"]}).runs(tmp_path)
    run.path.mkdir(parents=True)
    results = []
    with (run.path / ".run.lock").open("w") as held:
        fcntl.flock(held, fcntl.LOCK_EX)
        worker = threading.Thread(target=lambda: results.append(execute_run(run)))
        worker.start()
        worker.join(timeout=3.0)
        assert worker.is_alive() and not results  # waiting: nothing trained, nothing written
        assert sorted(p.name for p in run.path.iterdir()) == [".run.lock"]
        finished = {"steps": run.config.steps, "final_success": 0.5, "by": "the other process"}
        (run.path / "summary.json").write_text(json.dumps(finished))
        fcntl.flock(held, fcntl.LOCK_UN)
    worker.join(timeout=60)
    assert results == [finished]
    assert not (run.path / "metrics.csv").exists()  # read, not retrained


def test_a_one_worker_sweep_shows_each_runs_progress_under_its_own(tmp_path, capsys):
    """With one worker the runs train in the sweep's process, so each shows its own step bar
    under the sweep's run bar (a pool's workers show none: their bars would interleave)."""
    sweep = sweep_from_mapping({**TINY, "rewards": ["ot"]})
    run_sweep(sweep, tmp_path, workers=1, progress=True)
    err = capsys.readouterr().err
    assert f"sweep {tmp_path.name}" in err and "variable-pace ot s3" in err
