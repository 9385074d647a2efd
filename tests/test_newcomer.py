"""A newcomer's first hour: the example env runs end to end, errors name the real cause, inputs
are checked where they enter, the methods listing says every option."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from seqreward import registry
from seqreward.cli import main

ROOT = Path(__file__).resolve().parents[1]
MISSING = "no_such_env_module_xyz"


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    assert err.startswith("seqreward: error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    return err


def _env(**extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != registry.ENV_MODULES_VARIABLE}
    return {**env, "MUJOCO_GL": "egl", **extra}


# -- the example ----------------------------------------------------------------------------


def test_the_example_env_trains_sweeps_and_reports_and_the_cli_finds_it_again(tmp_path):
    """examples/custom_env.py from nothing to a report (small settings); its run directories
    name their module, so `seqreward report` finds the env with the folder on PYTHONPATH and
    names the module and the fix without it."""
    out = tmp_path / "pm"
    src = str(ROOT / "src")
    argv = ["--out", str(out), "--steps", "100", "--reps", "50", "--rewards", "sdtw+", "ot"]
    done = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "custom_env.py"), *argv],
        env=_env(PYTHONPATH=src),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    runs = sorted(p.parent.relative_to(out).as_posix() for p in out.rglob("summary.json"))
    assert runs == [
        f"runs/{task}/{reward}/sac-seed0" for task in ("arc", "line") for reward in ("ot", "sdtw+")
    ]
    record = json.loads((out / "runs/arc/ot/sac-seed0/config.json").read_text())
    assert record["env"] == "pointmass" and record["env_module"] == "custom_env"
    summary = json.loads((out / "runs/arc/ot/sac-seed0/summary.json").read_text())
    assert summary["steps"] == 100 and 0 <= summary["final_success"] <= 1
    assert "## sac (pointmass)" in (out / "report.md").read_text()

    report = [sys.executable, "-m", "seqreward.cli", "report", str(out), "--reps", "20"]
    found = subprocess.run(
        [*report, "--out", str(tmp_path / "again")],
        env=_env(PYTHONPATH=f"{src}:{ROOT / 'examples'}"),
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert found.returncode == 0, found.stderr[-3000:]
    assert (tmp_path / "again" / "report.md").is_file()
    lost = subprocess.run(
        report, env=_env(PYTHONPATH=src), capture_output=True, text=True, timeout=300, cwd=tmp_path
    )
    assert lost.returncode == 2 and lost.stderr.count("\n") == 1, lost.stderr
    assert "env 'pointmass' is registered by module 'custom_env'" in lost.stderr
    assert "No module named 'custom_env'" in lost.stderr and "PYTHONPATH" in lost.stderr


# -- errors that name the real cause --------------------------------------------------------


@pytest.fixture
def broken_env_modules(monkeypatch):
    """SEQREWARD_ENV_MODULES naming a module that does not exist, read afresh."""
    monkeypatch.setenv(registry.ENV_MODULES_VARIABLE, MISSING)
    monkeypatch.setattr(registry, "_loaded_envs", False)
    monkeypatch.setattr(registry, "_BROKEN", {})


def _assert_names_the_broken_module(err: str) -> None:
    assert f"SEQREWARD_ENV_MODULES names '{MISSING}'" in err
    assert f"ModuleNotFoundError: No module named '{MISSING}'" in err
    assert "PYTHONPATH" in err


def test_train_with_an_unimportable_env_module_names_env_module_error_and_fix(
    broken_env_modules, capsys
):
    assert main(["train", "pointmass", "--steps", "10"]) == 2
    err = _one_line_error(capsys)
    assert "env 'pointmass' is not registered" in err
    _assert_names_the_broken_module(err)


def test_sweep_with_an_unimportable_env_module_names_it(broken_env_modules, tmp_path, capsys):
    (tmp_path / "s.yaml").write_text(
        "env: pointmass\ntasks: [line]\nrewards: [ot]\nseeds: [0]\nsteps: 10\n"
    )
    assert main(["sweep", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "out")]) == 2
    err = _one_line_error(capsys)
    assert "env 'pointmass' is not registered" in err
    _assert_names_the_broken_module(err)


def test_inspect_with_an_unimportable_env_module_names_it(broken_env_modules, tmp_path, capsys):
    np.save(tmp_path / "s.npy", np.zeros((4, 2)))
    argv = ["inspect", "--demo", str(tmp_path / "s.npy"), "--rollout", str(tmp_path / "s.npy")]
    assert main([*argv, "--out", str(tmp_path / "i")]) == 2
    _assert_names_the_broken_module(_one_line_error(capsys))


def test_report_of_runs_whose_env_module_is_gone_names_it_not_no_runs(tmp_path, capsys):
    run = tmp_path / "sweep" / "runs" / "a" / "ot" / "seed0"
    run.mkdir(parents=True)
    record = {"env": "ghost", "env_module": MISSING, "config": {"task": "a", "reward": "ot"}}
    (run / "config.json").write_text(json.dumps(record))
    (run / "summary.json").write_text(json.dumps({"task": "a", "final_success": 1.0}))
    assert main(["report", str(tmp_path / "sweep")]) == 2
    err = _one_line_error(capsys)
    assert f"env 'ghost' is registered by module '{MISSING}', which cannot be imported" in err
    assert f"No module named '{MISSING}'" in err and "PYTHONPATH" in err
    assert "no finished runs" not in err


def test_an_unknown_env_points_to_seqreward_env_modules(capsys):
    assert main(["train", "pointmass"]) == 2
    err = _one_line_error(capsys)
    assert "unknown env 'pointmass'" in err and "SEQREWARD_ENV_MODULES" in err
    assert "nav" in err  # the registered envs are listed


# -- contracts checked at registration ------------------------------------------------------


def _spec(config_class, run_class):
    return registry.EnvSpec(
        name="contract-probe", summary="", config_class=config_class, run_class=run_class
    )


@dataclass
class _Complete:
    task: str = "a"
    algo: str = "sac"
    reward: str = "ot"
    seed: int = 0
    steps: int = 10
    eval_every: int = 5
    checkpoint_every: int = 5
    threads: int = 1

    @property
    def rollout_steps(self) -> int:
        return 5


def test_register_names_the_run_hook_and_config_field_that_is_missing():
    from seqreward.training.run import Run

    class NoEvaluate(Run):
        metric_fields = ("step", "success")

        def setup(self): ...
        def make_venv(self): ...
        def new_model(self, venv): ...
        def algorithm(self): ...

    with pytest.raises(TypeError, match=r"NoEvaluate does not define evaluate \("):
        registry.register(_spec(_Complete, NoEvaluate))

    class Complete(NoEvaluate):
        def evaluate(self, model, step):
            return {"step": step, "success": 0.0}

    @dataclass
    class NoThreads:
        task: str = "a"
        algo: str = "sac"
        reward: str = "ot"
        seed: int = 0
        steps: int = 10
        eval_every: int = 5
        checkpoint_every: int = 5

    with pytest.raises(
        TypeError,
        match=r"NoThreads lacks the field\(s\) threads; a run's config needs "
        r"seqreward.training.run.CONFIG_FIELDS",
    ):
        registry.register(_spec(NoThreads, Complete))

    @dataclass
    class NoRollout(NoThreads):
        threads: int = 1

    with pytest.raises(TypeError, match="NoRollout needs a rollout_steps property"):
        registry.register(_spec(NoRollout, Complete))

    class NoSuccess(Complete):
        metric_fields = ("step", "return")

    with pytest.raises(TypeError, match="'step' and 'success' among them"):
        registry.register(_spec(_Complete, NoSuccess))
    try:
        spec = registry.register(_spec(_Complete, Complete))
        assert Complete.env == "contract-probe"  # the name, given once in the spec
    finally:
        registry.unregister("contract-probe")
    assert spec.run_class is Complete


def test_an_evaluate_row_without_success_is_named_with_its_hook():
    from seqreward.training.contract import check_metrics_row

    class Probe:
        metric_fields = ("step", "success", "distance")

    check_metrics_row(Probe, {"step": 1, "success": 0.5, "distance": 2.0})
    with pytest.raises(TypeError, match=r"Probe.evaluate returned a row without 'success'"):
        check_metrics_row(Probe, {"step": 1})
    with pytest.raises(TypeError, match=r"returned 'speed', not in Probe.metric_fields"):
        check_metrics_row(Probe, {"step": 1, "success": 0.0, "speed": 1.0})


# -- inputs checked where they enter --------------------------------------------------------


def test_a_demo_with_nan_frames_is_refused_when_the_reward_is_made_naming_them():
    from seqreward.distance import euclidean_distance
    from seqreward.errors import UsageError
    from seqreward.integration import SequenceReward

    demo = np.zeros((6, 2))
    demo[2, 0] = np.nan
    demo[4, 1] = np.inf
    with pytest.raises(UsageError, match=r"demo.npy has NaN or inf in 2 of its 6 frames \(frame"):
        SequenceReward(demo, euclidean_distance, "sdtw+", demo_name="demo.npy")
    with pytest.raises(UsageError, match=r"frame\(s\) 2, 4\)"):
        SequenceReward(demo, euclidean_distance, "sdtw+")
    with pytest.raises(UsageError, match=r"demo has no frames \(shape \(0, 2\)\)"):
        SequenceReward(np.zeros((0, 2)), euclidean_distance)
    with pytest.raises(UsageError, match=r"demo has shape \(5,\).*demo\[:, None\]"):
        SequenceReward(np.zeros(5), euclidean_distance)


def test_a_demo_of_the_wrong_frame_rank_for_its_distance_is_refused_in_its_own_shapes():
    from seqreward.distance import pose_distance
    from seqreward.errors import UsageError
    from seqreward.integration import SequenceReward

    with pytest.raises(UsageError, match=r"pose_distance cannot compare demo's frames of shape"):
        SequenceReward(np.zeros((4, 3)), pose_distance)
    SequenceReward(np.zeros((4, 18, 3)), pose_distance)  # its (G, 3) frames are fine


def test_the_first_learner_frame_is_compared_with_the_demo_at_the_first_step():
    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv

    from seqreward.distance import euclidean_distance
    from seqreward.errors import UsageError
    from seqreward.integration import EpisodeRewardVecEnv, SequenceReward

    reward = SequenceReward(np.zeros((5, 2)), euclidean_distance)  # 2-d demo frames
    venv = EpisodeRewardVecEnv(
        DummyVecEnv([lambda: gym.make("Pendulum-v1")]), reward, frame_key=None
    )
    venv.reset()
    with pytest.raises(UsageError) as caught:
        venv.step(np.zeros((1, 1)))  # the first of Pendulum's 200 steps
    message = str(caught.value)
    assert "the learner's frame, the observation (frame_key=None), has shape (3,)" in message
    assert "the demo's frames have shape (2,) (demo (5, 2))" in message
    matched = EpisodeRewardVecEnv(
        DummyVecEnv([lambda: gym.make("Pendulum-v1")]),
        SequenceReward(np.zeros((5, 3)), euclidean_distance),
        frame_key=None,
    )
    matched.reset()
    matched.step(np.zeros((1, 1)))  # (3,) frames against (3,) demo frames


def test_a_budget_that_is_not_whole_rollouts_says_what_the_run_trains(
    tmp_path, capsys, monkeypatch
):
    """... once: a second run of the same budget (the main job's 16) prints nothing again, and
    nor does a process started after the note (a sweep's worker)."""
    from seqreward.errors import NOTES_VARIABLE
    from toy_env import ToyConfig

    monkeypatch.delenv(NOTES_VARIABLE, raising=False)

    spec = registry.get_env("toy")
    config = ToyConfig(task="walk", steps=40, eval_every=64, checkpoint_every=64)
    assert config.rollout_steps == 16  # 2 envs x 8 steps: 40 rounds up to 48
    summary = spec.train(config, tmp_path / "run", progress=False)
    err = capsys.readouterr().err
    assert "steps=40 is not a whole number of rollouts (16 env steps each" in err
    assert "the run trains 48 steps (whole-rollout budgets near it: 32 and 48)" in err
    assert summary["steps"] == 48
    spec.train(config, tmp_path / "again", progress=False)
    assert "not a whole number" not in capsys.readouterr().err
    child = subprocess.run(
        [sys.executable, "-c", "from seqreward.errors import note; note(input())"],
        input=err.split("seqreward: note: ", 1)[1].splitlines()[0],
        capture_output=True,
        text=True,
        env=dict(os.environ),
    )
    assert child.returncode == 0 and child.stderr == ""


# -- the methods listing --------------------------------------------------------------------


def _listed_options(out: str) -> dict[str, dict[str, tuple[str, str]]]:
    """``{method: {option: (default text, meaning)}}`` from `seqreward methods`' output."""
    listed: dict[str, dict[str, tuple[str, str]]] = {}
    for line in out.splitlines():
        if not line.startswith(" "):
            current = listed.setdefault(line.split(":")[0], {})
        else:
            pair, _, meaning = line.strip().partition(" ")
            key, _, default = pair.partition("=")
            current[key] = (default, meaning.strip())
    return listed


def test_methods_lists_each_option_with_its_true_default_and_a_meaning(capsys):
    """Every listed option is accepted at its listed default and gives the rewards of leaving
    it out (the default is the real one); sdtw+ lists tau and transform; an option it does not
    list is refused."""
    import seqreward
    from seqreward import METHODS

    assert main(["methods"]) == 0
    listed = _listed_options(capsys.readouterr().out)
    assert list(listed) == list(METHODS)
    assert {"tau", "transform", "context", "max_cost", "gamma"} <= set(listed["sdtw+"])
    assert set(listed["ot"]) >= {"reg", "tau", "transform"}
    cost = np.abs(np.linspace(0, 3, 7)[:, None] - np.linspace(0, 3, 4)[None, :])
    for method, options in listed.items():
        plain = seqreward.sequence_reward(cost, method)
        for option, (default, meaning) in options.items():
            assert meaning and meaning != "(undocumented)", (method, option)
            value = METHODS[method].options[option]
            assert default == str(value)
            np.testing.assert_array_equal(
                seqreward.sequence_reward(cost, method, **{option: value}), plain
            )
        with pytest.raises(ValueError, match="does not take option"):
            seqreward.sequence_reward(cost, method, not_an_option=1)


def test_methods_help_says_what_it_lists(capsys):
    with pytest.raises(SystemExit):
        main(["methods", "--help"])
    text = capsys.readouterr().out
    assert "each option it accepts, its default" in text and "sequence_reward" in text
    assert main(["methods", "sdtw+"]) == 0
    assert capsys.readouterr().out.startswith("sdtw+: soft-DTW + progress bonus")


# -- Meta-World beside seqreward ------------------------------------------------------------


@pytest.mark.parametrize(
    "imports",
    [
        "import seqreward.envs.metaworld.env; import metaworld",
        "import metaworld, seqreward.envs.metaworld.env",
    ],
    ids=["seqreward-first", "metaworld-first"],
)
def test_metaworld_builds_its_own_envs_in_a_process_that_imported_seqreward_envs_metaworld(
    imports,
):
    """metaworld 3.1.1 alone raises its weld-row broadcast error under MuJoCo 4; importing
    seqreward.envs.metaworld.env (before or after metaworld) leaves gym.make working."""
    pytest.importorskip("metaworld")
    code = (
        f"{imports}\nimport gymnasium as gym\n"
        "env = gym.make('Meta-World/MT1', env_name='button-press-v3')\n"
        "obs, _ = env.reset(seed=0)\nprint(obs.shape)\n"
    )
    env = _env(PYTHONPATH=str(ROOT / "src"))
    done = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip() == "(39,)"
    alone = subprocess.run(
        [sys.executable, "-c", code.replace("seqreward.envs.metaworld.env", "sys")],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert "could not broadcast" in alone.stderr  # what the fix is for: metaworld alone fails


# -- one run-directory layout ---------------------------------------------------------------


def test_train_and_sweep_put_a_run_at_the_same_place_below_their_roots(tmp_path, capsys):
    import toy_env  # noqa: F401 - registers the toy env

    argv = ["train", "toy", "--task", "back", "--steps", "16", "--eval-every", "16"]
    assert main([*argv, "--reward", "ot", "--no-progress"]) == 0  # from tmp_path (conftest)
    trained = sorted(p.parent for p in Path("runs").rglob("summary.json"))
    assert trained == [Path("runs/toy/back/ot/seed0")]
    (tmp_path / "s.yaml").write_text(
        "env: toy\ntasks: [back]\nrewards: [ot]\nseeds: [0]\nsteps: 16\neval_every: 16\n"
    )
    assert main(["sweep", "s.yaml", "--out", "sw", "--dry-run"]) == 0
    assert "sw/runs/back/ot/seed0" in capsys.readouterr().out


# -- the README's Stable-Baselines3 snippet -------------------------------------------------


def test_the_readme_sb3_snippet_runs_and_prints_the_sequence_return(tmp_path):
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Training with Stable-Baselines3") :]
    start = section.index("```python\n") + len("```python\n")
    code = section[start : section.index("\n```", start)]
    assert "torch.set_num_threads(1)" in code
    done = subprocess.run(
        [sys.executable, "-c", code],
        env=_env(PYTHONPATH=str(ROOT / "src")),
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    # 2,000 steps over 4 envs are 500 steps each: two whole 200-step episodes per env
    assert done.stdout.startswith("8 episodes, mean sequence return "), done.stdout


# -- inspect's figure -----------------------------------------------------------------------


def test_inspect_gives_each_method_its_own_reward_axis_and_draws_2d_states(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from seqreward import sequence_reward
    from seqreward.experiments.inspect import inspect_figure, state_cost

    demo = np.stack([np.linspace(0, 1, 5), np.zeros(5)], axis=1)
    rollout = np.stack([np.linspace(0, 1.2, 12), 0.1 * np.ones(12)], axis=1)
    cost = state_cost(rollout, demo)
    rewards = {m: sequence_reward(cost, m) for m in ("ot", "sdtw+")}
    assert rewards["sdtw+"].max() > 4 * rewards["ot"].max()  # one shared axis would flatten ot
    fig = inspect_figure(demo, rollout, cost, rewards)
    axes = {ax.get_label(): ax for ax in fig.axes}
    for m, values in rewards.items():
        ax = axes[f"rewards:{m}"]
        np.testing.assert_allclose(ax.lines[0].get_ydata(), values)
        low, high = ax.get_ylim()
        assert low <= values.min() and values.max() <= high
        assert high - low < 2 * (values.max() - values.min()) + 1e-6  # scaled to its own range
    assert (
        not axes["rewards:ot"].get_shared_y_axes().joined(axes["rewards:ot"], axes["rewards:sdtw+"])
    )
    drawn = [np.column_stack(line.get_data()) for line in axes["states"].lines]
    np.testing.assert_allclose(drawn[0], demo)
    np.testing.assert_allclose(drawn[1], rollout)
    plt.close(fig)
    wide = inspect_figure(np.zeros((5, 4)), np.ones((6, 4)), np.ones((6, 5)), rewards={})
    assert "states" not in {ax.get_label() for ax in wide.axes}  # 4-D states: no picture
    plt.close(wide)


# -- the house's boundaries -----------------------------------------------------------------


def test_an_env_module_the_registry_refuses_breaks_only_the_command_that_uses_it(tmp_path):
    """A user's config without ``algo``: ``--help`` and the other commands work, and ``train``
    of that env answers in one line naming the missing field and where the list lives."""
    (tmp_path / "noalgo_env.py").write_text(
        "from dataclasses import dataclass\n"
        "from seqreward.registry import EnvSpec, register\n"
        "from seqreward.training.run import Run, RunConfig\n\n"
        "@dataclass\n"
        "class ToyConfig(RunConfig):\n"
        "    task: str = 'a'\n\n"
        "register(EnvSpec(name='toy', summary='toy', config_class=ToyConfig, run_class=Run))\n"
    )
    env = {**os.environ, "PYTHONPATH": str(tmp_path), "SEQREWARD_ENV_MODULES": "noalgo_env"}
    command = [sys.executable, "-m", "seqreward.cli"]
    helped = subprocess.run([*command, "--help"], env=env, capture_output=True, text=True)
    assert helped.returncode == 0 and "COMMAND" in helped.stdout
    train = subprocess.run([*command, "train", "toy"], env=env, capture_output=True, text=True)
    assert train.returncode == 2 and train.stderr.count("\n") == 1, train.stderr
    assert "ToyConfig lacks the field(s) algo" in train.stderr
    assert "seqreward.training.run.CONFIG_FIELDS" in train.stderr


def test_a_run_whose_venv_has_no_ledger_or_whose_buffer_is_plain_is_refused_with_the_fix(tmp_path):
    """make_venv without the EpisodeRewardVecEnv, and new_model with SB3's own RolloutBuffer
    (it trains on the env reward alone and never claims an episode's sequence reward), each fail
    before training with a TypeError naming the hook and the fix."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv

    from toy_env import LineEnv, ToyConfig, ToyRun

    class NoLedger(ToyRun):
        def make_venv(self):
            return DummyVecEnv([LineEnv])

    class PlainBuffer(ToyRun):
        def new_model(self, venv):
            return PPO("MlpPolicy", venv, n_steps=8, batch_size=8, device="cpu")  # SB3's buffer

    config = ToyConfig(task="walk", steps=16, eval_every=16, checkpoint_every=16)
    with pytest.raises(TypeError, match=r"NoLedger.make_venv returned DummyVecEnv, not an Ep"):
        NoLedger(config, tmp_path / "a", progress=False).run()
    with pytest.raises(
        TypeError, match=r"PlainBuffer.new_model built a model whose buffer is RolloutBuffer, not"
    ):
        PlainBuffer(config, tmp_path / "b", progress=False).run()


def test_an_off_policy_model_with_a_plain_replay_buffer_is_refused_with_the_fix():
    """SB3's own ReplayBuffer would train SAC on the env reward alone: refused, naming the fix."""
    from stable_baselines3 import SAC

    from seqreward.training.contract import check_model

    model = SAC("MlpPolicy", "Pendulum-v1", buffer_size=100, device="cpu")
    with pytest.raises(
        TypeError,
        match=r"buffer is ReplayBuffer, not a sequence buffer.*"
        r"replay_buffer_class=SequenceReplayBuffer",
    ):
        check_model(type("MyRun", (), {}), model)


@pytest.mark.parametrize("weight", [0.0, 0.5])
def test_env_reward_weight_adds_the_envs_reward_at_that_weight(weight):
    """The reward a learner trains on is env_reward_weight x the env's reward + the sequence
    reward, by hand on Pendulum (its reward is -(theta^2 + 0.1 theta_dot^2 + 0.001 u^2))."""
    from dataclasses import dataclass

    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv

    from seqreward.integration import EpisodeRewardVecEnv
    from seqreward.training.contract import apply_env_reward
    from seqreward.training.run import RunConfig

    @dataclass
    class Config(RunConfig):
        pass

    venv = EpisodeRewardVecEnv(
        DummyVecEnv([lambda: gym.make("Pendulum-v1")]),
        lambda f: np.zeros(f.shape[:2]),
        frame_key=None,
    )
    apply_env_reward(Config(env_reward_weight=weight), venv)
    venv.seed(0)
    obs = venv.reset()
    theta, speed = np.arctan2(obs[0, 1], obs[0, 0]), obs[0, 2]
    _, reward, _, _ = venv.step(np.zeros((1, 1)))
    by_hand = -(((theta + np.pi) % (2 * np.pi) - np.pi) ** 2 + 0.1 * speed**2)
    assert reward[0] == pytest.approx(weight * by_hand, rel=1e-5, abs=1e-7)
    assert RunConfig().env_reward_weight == 0.0  # a user's env: pure imitation unless asked
