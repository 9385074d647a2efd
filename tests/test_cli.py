"""Smoke tests of the console script (subprocesses), and its one-line errors (in-process)."""

import csv
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from seqreward.cli import main


def run_cli(*args, check=True):
    """The console script in its own process (what a user runs)."""
    return subprocess.run(
        [sys.executable, "-m", "seqreward.cli", *args], capture_output=True, text=True, check=check
    )


def run_main(capsys, *args, check=True) -> subprocess.CompletedProcess:
    """The same command in this process (the same parser and code, without a second process's
    start-up): its exit code and output as :func:`run_cli` gives them."""
    capsys.readouterr()
    code = main(list(args))
    out, err = capsys.readouterr()
    assert code == 0 or not check, err
    return subprocess.CompletedProcess(args, code, out, err)


def test_showcase_writes_its_results_and_ranks_order(tmp_path, capsys):
    result = run_main(capsys, "showcase", "--out", str(tmp_path), "--frames", "16")
    assert "sdtw+" in result.stdout
    totals = json.loads((tmp_path / "totals.json").read_text())
    assert set(totals) == {"ot", "dtw", "sdtw", "dtw+", "sdtw+", "temporal-ot", "orca", "nearest"}
    # Proposition 2 visible in the output: OT scores the reversed learner like the in-order one
    assert abs(totals["ot"]["in-order"] - totals["ot"]["reversed"]) < 1e-9
    assert totals["sdtw+"]["in-order"] > totals["sdtw+"]["reversed"]
    assert (tmp_path / "showcase.png").stat().st_size > 10_000
    assert (tmp_path / "rewards.csv").read_text().startswith("method,learner,step,reward")


def test_methods_lists_every_method():
    from seqreward import METHODS

    out = run_cli("methods").stdout
    for name in ("ot", "dtw", "sdtw", "dtw+", "sdtw+", "temporal-ot", "orca", "nearest"):
        assert name in out
    lines = out.splitlines()
    start = lines.index("sdtw+: soft-DTW + progress bonus (paper)")
    block = lines[start + 1 : start + 1 + len(METHODS["sdtw+"].options)]
    for option in ("gamma=5.0", "bonus=forward", "bonus_normalize=False", "bonus_gate=False"):
        assert any(line.split()[0] == option for line in block), block


def test_bad_arguments_fail_with_a_message():
    result = run_cli("showcase", "--frames", "1", check=False)
    assert result.returncode == 2 and "--frames must be >= 2" in result.stderr


def test_train_nav_writes_a_complete_run_directory(tmp_path, capsys):
    out = tmp_path / "run"
    result = run_main(
        capsys,
        "train",
        "nav",
        "--demo",
        "variable-pace",
        "--reward",
        "sdtw+",
        "--steps",
        "640",
        "--seed",
        "3",
        "--out",
        str(out),
        "--no-progress",
    )
    assert "final success" in result.stdout
    for name in ("config.json", "metrics.csv", "model.zip", "trajectory.png", "policy.gif"):
        assert (out / name).is_file(), name
    assert list((out / "tb").rglob("events.out.tfevents.*"))
    summary = json.loads((out / "summary.json").read_text())
    from seqreward.envs.nav.env import parse_demo, visited_in_order

    cells = [tuple(int(v) for v in c.split(",")) for c in summary["final_cells"].split()]
    assert summary["steps"] == 640 and len(cells) == 8  # one 8-step deterministic episode
    # the score is the final path's in-order visits of the demo, recomputed here
    assert summary["final_success"] == visited_in_order(cells, parse_demo("variable-pace"))
    rows = [line.split(",")[1] for line in (out / "metrics.csv").read_text().splitlines()[1:]]
    assert summary["best_success"] == max(map(float, rows))
    header = (out / "metrics.csv").read_text().splitlines()[0]
    assert header.startswith("step,success,sequence_return")


def test_audit_shows_the_propositions(tmp_path, capsys):
    out = run_main(capsys, "audit", "nav", "--demo", "constant-pace", "--out", str(tmp_path))
    out, diagnosis = out.stdout.split("Diagnosis (`seqreward diagnose nav`'s, on this command's")
    assert "6561 distinct paths" in out
    hard, soft = out.split("Entropy-regularised optimum")
    rows = {line.split()[0]: line.split() for line in hard.splitlines()[2:] if line.strip()}
    assert rows["sdtw+"][3] == "1.00"  # the return-maximiser follows the demo in order
    assert rows["dtw"][3] == "0.00"  # DTW's optimum stalls (Prop. 3)
    assert rows["ot"][2] == "2" and rows["ot"][3] == "0.50-1.00"  # OT ties the reversal
    soft_rows = {line.split()[0]: line.split() for line in soft.splitlines()[2:] if line.strip()}
    assert soft_rows["sdtw+"][1] == "0.00" and soft_rows["sdtw+"][-2] == "1.00"  # alpha 1, 0.01
    for name in ("audit.csv", "soft_optimal.csv", "soft_optimal.png"):
        assert (tmp_path / name).is_file()
    # then the diagnosis, byte for byte `seqreward diagnose nav`'s (audit is that command plus
    # the exhaustive detail; mutation tried: the audit's diagnosis at discount 0.9 fails here)
    assert "recommendation: " in diagnosis
    alone = run_main(capsys, "diagnose", "nav", "--demo", "constant-pace", "--out", "alone")
    assert alone.stdout.strip() in diagnosis.replace(str(tmp_path), "alone")
    for name in ("diagnosis.csv", "summary.csv"):
        assert (tmp_path / name).read_bytes() == (Path("alone") / name).read_bytes()


def test_reward_library_imports_without_torch():
    code = "import sys, seqreward; assert 'torch' not in sys.modules, 'torch imported'"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_inspect_plots_and_tabulates_every_method(tmp_path, capsys, monkeypatch):
    import numpy as np

    demo = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 1.0]])
    rollout = np.repeat(demo, 4, axis=0)
    np.save(tmp_path / "demo.npy", demo)
    np.save(tmp_path / "rollout.npy", rollout)
    out = tmp_path / "inspect"
    run_main(
        capsys,
        "inspect",
        "--demo",
        str(tmp_path / "demo.npy"),
        "--rollout",
        str(tmp_path / "rollout.npy"),
        "--out",
        str(out),
    )
    lines = (out / "rewards.csv").read_text().splitlines()
    from seqreward import METHODS

    assert lines[0] == ",".join(["step", *METHODS]) and len(lines) == 13  # nearest included
    assert (out / "inspect.png").stat().st_size > 10_000
    monkeypatch.chdir(tmp_path)
    bad = run_main(capsys, "inspect", "--demo", "demo.gif", "--rollout", "x.npy", check=False)
    assert bad.returncode == 2 and "does not exist" in bad.stderr


def test_a_command_that_trains_nothing_imports_neither_torch_nor_jax(tmp_path, monkeypatch):
    """As a command, seqreward turns POT's JAX and torch backends off (seconds per process; the
    workers it starts inherit the setting), and building the parser (every env's flags, the
    encoder's included) imports no torch: ``methods``, then POT, import neither. Called from
    Python with arguments it changes no variable. Mutations tried: the encoder's training
    config read from ``seqreward.visual.train`` (torch) for its flags, and POT's torch backend
    left on: each fails here."""
    from seqreward.cli import POT_BACKENDS_OFF, main

    code = (
        "import sys; from seqreward.cli import main; sys.argv = ['seqreward', 'methods']; "
        "assert main() == 0; import ot; "
        "heavy = {'jax', 'torch'} & set(sys.modules); assert not heavy, heavy"
    )
    env = {k: v for k, v in os.environ.items() if k not in POT_BACKENDS_OFF}
    subprocess.run([sys.executable, "-c", code], check=True, env=env, cwd=tmp_path)
    for key in POT_BACKENDS_OFF:
        monkeypatch.delenv(key, raising=False)
    assert main(["methods"]) == 0
    assert not any(key in os.environ for key in POT_BACKENDS_OFF)


def test_inspect_videos_with_the_visual_distance(tmp_path, capsys):
    from importlib import resources

    import numpy as np

    from seqreward.experiments.inspect import load_sequence, visual_cost

    gif = resources.files("seqreward.envs.humanoid").joinpath("data/demos/left-arm-up/demo.gif")
    frames = load_sequence(Path(str(gif)))
    assert frames.dtype == np.uint8 and frames.shape[0] == 10 and frames.shape[-1] == 3
    cost = visual_cost(frames, frames)
    # each frame is nearest to itself or a neighbour (consecutive demo frames are 1/10 apart)
    assert (np.abs(cost.argmin(axis=1) - np.arange(10)) <= 1).all()
    out = tmp_path / "inspect"
    result = run_main(
        capsys, "inspect", "--demo", "left-arm-out", "--rollout", str(gif), "--out", str(out)
    )
    assert "visual distance" in result.stdout
    assert len((out / "rewards.csv").read_text().splitlines()) == 11
    assert (out / "inspect.png").stat().st_size > 10_000
    # one view of the two the default encoder reads: not rendered as the demo is
    np.savez(tmp_path / "front.npz", frames=np.ascontiguousarray(frames[:, :, :64]))
    front = str(tmp_path / "front.npz")
    bad = run_main(capsys, "inspect", "--demo", "left-arm-out", "--rollout", front, check=False)
    assert bad.returncode == 2 and "rendered the same way" in bad.stderr


BAD_INPUT = [  # (argv, what the one-line message must say); paths are relative to tmp_path
    (["train", "humanoid", "--resume", "empty", "--steps", "960"], "no config.json"),
    (["train", "humanoid", "--resume", "missing"], "no config.json"),
    (["train", "humanoid", "--resume", "corrupt"], "is not a run's config"),
    (["train", "humanoid", "--task", "no-such-task"], "no demo 'no-such-task'"),
    (["train", "humanoid", "--steps", "100"], "smaller than one rollout"),
    (["train", "humanoid", "--device", "gpu0"], "device must be"),
    (["train", "humanoid", "--first-episode-scale", "-1"], "first_episode_scale"),
    (["train", "humanoid", "--distance", "visual", "--encoder", "empty"], "no encoder.json"),
    (["replay", "missing"], "no config.json"),
    (["train", "nav", "--demo", "missing.txt"], "demo file 'missing.txt' does not exist"),
    (["train", "nav", "--demo", "9,9"], "outside the 3x5 grid"),
    (["train", "nav", "--learning-rate", "-1"], "learning_rate must be > 0"),
    (["train", "nav", "--checkpoint-every", "-5"], "checkpoint_every must be >= 1, got -5."),
    (["train", "humanoid", "--threads", "0"], "threads must be >= 1, got 0."),
    (["train", "humanoid", "--updates-per-step", "inf"], "updates_per_step must be a finite"),
    (["train", "nav", "--resume", "nav-run", "--seed", "3"], "these flags were given: --seed."),
    (["audit", "nav", "--demo", "missing.txt"], "does not exist"),
    (["audit", "nav", "--methods", "no-such-method"], "unknown reward"),
    (["audit", "nav", "--alphas", "1,a"], "--alphas expects a comma-separated list of floats"),
    (["audit", "nav", "--discount", "1.5"], "discount must be in (0, 1]"),
    (["main", "--seeds", "9,x"], "--seeds expects a comma-separated list of ints"),
    (["train", "nav", "--set", "no_such_field=1"], "no_such_field"),
    (["train", "nav", "--set", "algo=sac"], "algo must be ppo or dqn"),
    (["train", "nav", "--set", "ent_coef=abc"], "ent_coef expects a float, got 'abc'"),
    (["train", "humanoid", "--batch-size", "x"], "batch_size expects an int"),
    (["train", "humanoid", "--resume", "nav-run"], "is a nav run"),
    (["audit", "nav", "--alphas", "x"], "--alphas expects a comma-separated list of floats"),
    (["report", "missing"], "does not exist"),
    (["report", "empty"], "no finished runs"),
    (["inspect", "--demo", "states.npy", "--rollout", "missing.npy"], "does not exist"),
    (["inspect", "--demo", "no-such-task", "--rollout", "states.npy"], "no demo"),
    (["inspect", "--demo", "states.npy", "--rollout", "states.npy", "--methods", "x"], "unknown"),
    (["sweep", "missing.yaml", "--out", "sweep"], "does not exist"),
    (["sweep", "broken.yaml", "--out", "sweep"], "not valid YAML"),
    (["encoder", "eval", "--data", "missing"], "no manifest.json"),
    (["encoder", "eval", "--data", "empty", "--model", "empty"], "no encoder.json"),
    (["encoder", "train", "--data", "empty", "--epochs", "1"], "no manifest.json"),
    (["encoder", "fidelity", "--tasks", "no-such-task"], "no demo"),
    (["encoder", "fidelity", "--rollouts", "0"], "--rollouts"),
]


@pytest.mark.parametrize(("argv", "message"), BAD_INPUT, ids=[" ".join(a) for a, _ in BAD_INPUT])
def test_wrong_input_and_paths_give_one_line_errors(argv, message, tmp_path, monkeypatch, capsys):
    import numpy as np

    monkeypatch.chdir(tmp_path)
    (tmp_path / "empty").mkdir()
    (tmp_path / "corrupt").mkdir()
    (tmp_path / "corrupt" / "config.json").write_text("{not json")
    (tmp_path / "broken.yaml").write_text("env: nav\ntasks: [\n")
    (tmp_path / "nav-run").mkdir()
    (tmp_path / "nav-run" / "config.json").write_text('{"env": "nav", "config": {}}')
    np.save(tmp_path / "states.npy", np.zeros((4, 2)))
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("seqreward: error: ") and err.count("\n") == 1, err
    assert message in err and "Traceback" not in err


def test_internal_errors_keep_their_traceback(tmp_path, monkeypatch):
    from seqreward.experiments import report

    def bug(*args, **kwargs):
        raise ValueError("an internal bug")

    monkeypatch.setattr(report, "write_report", bug)
    with pytest.raises(ValueError, match="an internal bug"):  # not turned into a one-liner
        main(["report", str(tmp_path)])


def test_nav_first_episode_scale_fixes_the_factor_and_is_recorded(tmp_path):
    from dataclasses import replace

    import numpy as np

    from seqreward.envs.nav.run import NavConfig, NavRun, sequence_reward_fn

    config = NavConfig(reward="orca", steps=64, n_envs=8, eval_every=64, first_episode_scale=10.0)
    plain = sequence_reward_fn(replace(config, first_episode_scale=None))
    scaled = sequence_reward_fn(config)
    first = np.array([[[0, 1], [0, 2], [0, 3], [0, 4], [1, 4], [2, 4], [2, 3], [2, 3]]])
    later = np.array([[[1, 0], [2, 0], [2, 1], [2, 2], [2, 3], [2, 3], [2, 3], [2, 3]]])
    factor = 10.0 / (abs(plain(first).sum()) + 1e-5)  # the releases' 10 / (|R_1| + 1e-5)
    np.testing.assert_allclose(scaled(first), factor * plain(first))
    np.testing.assert_allclose(scaled(later), factor * plain(later))  # fixed after episode 1
    assert abs(scaled(first).sum()) == pytest.approx(10.0, rel=1e-5)

    NavRun(config, tmp_path / "run", progress=False).run()
    saved = json.loads((tmp_path / "run" / "config.json").read_text())
    assert saved["env"] == "nav" and saved["config"]["first_episode_scale"] == 10.0
    with pytest.raises(ValueError, match="first_episode_scale"):
        NavConfig(first_episode_scale=0.0)


def test_inspects_rewards_are_each_methods_reward_on_the_hand_computed_cost(tmp_path, capsys):
    """rewards.csv against sequence_reward on the Euclidean cost written out by hand, per
    method and step, with a reward option passed through (tau 0.5). Mutations tried: the
    state cost squared (no square root); the CSV's columns in reversed method order; the
    reward options dropped on the way to the methods: each fails here."""
    import numpy as np

    from seqreward.rewards import METHODS, sequence_reward

    rng = np.random.default_rng(4)
    demo = rng.random((5, 3))
    rollout = np.concatenate([demo[:2], demo[:2] + 0.1, demo[3:], rng.random((3, 3))])
    np.save(tmp_path / "demo.npy", demo)
    np.save(tmp_path / "rollout.npy", rollout)
    out = tmp_path / "inspect"
    args = ["--demo", str(tmp_path / "demo.npy"), "--rollout", str(tmp_path / "rollout.npy")]
    run_main(capsys, "inspect", *args, "--reward-option", "tau=0.5", "--out", str(out))
    cost = np.zeros((len(rollout), len(demo)))
    for t in range(len(rollout)):
        for j in range(len(demo)):
            cost[t, j] = sum((rollout[t, k] - demo[j, k]) ** 2 for k in range(3)) ** 0.5
    with (out / "rewards.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert [int(r["step"]) for r in rows] == list(range(len(rollout)))
    assert set(rows[0]) == {"step", *METHODS}
    for method in METHODS:
        expected = sequence_reward(cost, method, tau=0.5)
        got = np.array([float(r[method]) for r in rows])
        np.testing.assert_allclose(got, expected, rtol=1e-6, atol=1e-9, err_msg=method)
    assert len({tuple(np.round(sequence_reward(cost, m, tau=0.5), 6)) for m in METHODS}) == len(
        METHODS
    )


def test_a_nav_run_trains_on_rewards_scaled_by_its_first_episode(tmp_path, monkeypatch):
    """Every reward the run computed (its rollouts' episodes and its evaluations) against the
    unscaled reward of the same frames times 10 / (|first training episode's return| + 1e-5),
    and that factor saved in the checkpoint for resumes. Mutation tried: NavRun.setup building
    its reward without first_episode_scale (the config still records 10): fails here, where
    test_nav_first_episode_scale_fixes_the_factor_and_is_recorded passes."""
    import pickle
    from dataclasses import replace

    import numpy as np

    from seqreward.envs.nav import run as nav
    from seqreward.envs.nav.run import NavConfig, NavRun

    calls = []
    original = nav.sequence_reward_fn

    def recorded(config):
        reward = original(config)

        class Recorded(type(reward)):
            def __call__(self, frames, open_end=False):
                out = super().__call__(frames, open_end)
                calls.append((np.array(frames), np.array(out)))
                return out

        reward.__class__ = Recorded
        return reward

    monkeypatch.setattr(nav, "sequence_reward_fn", recorded)
    config = NavConfig(reward="orca", steps=64, n_envs=8, eval_every=64, first_episode_scale=10.0)
    NavRun(config, tmp_path / "run", progress=False).run()
    plain = original(replace(config, first_episode_scale=None))
    assert len(calls) >= 2  # the training rollout's episodes, then the evaluation's
    factor = 10.0 / (abs(plain(calls[0][0])[0].sum()) + 1e-5)
    assert factor != pytest.approx(1.0)
    for frames, rewards in calls:
        np.testing.assert_allclose(rewards, factor * plain(frames), rtol=1e-9)
    state = pickle.loads((tmp_path / "run" / "checkpoint" / "state.pkl").read_bytes())
    assert state["episode_scale"] == pytest.approx(factor, rel=1e-12)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["diagnose", "demo.npy", "--episode-length", "50"],
            "did you mean `seqreward diagnose --demo demo.npy`?",
        ),
        (
            ["diagnose", "--demo", "d.npy", "--episodes", "50"],
            "has no flag --episodes; did you mean --episode-length?",
        ),
        (
            ["train", "nav", "--sed", "3"],
            "`seqreward train nav` has no flag --sed; did you mean --seed?",
        ),
        (
            ["train", "nav", "--episode-len", "60"],
            "has no flag --episode-len; did you mean --episode-length?",
        ),
        (
            ["diagnose", "metaworld", "--seedz", "1"],
            "`seqreward diagnose metaworld` has no flag --seedz",
        ),
    ],
    ids=["path-as-env", "unknown-before-value", "near-flag", "no-abbreviation", "env-subcommand"],
)
def test_a_mistyped_command_line_is_answered_with_the_argument_and_its_fix(argv, message, capsys):
    """argparse alone answers these with the wrong argument (ENV), the top-level usage, or
    silently takes an abbreviation."""
    from seqreward.cli import main

    assert main(argv) == 2
    error = capsys.readouterr().err
    assert message in error and error.count("\n") == 1, error


def test_a_valid_abbreviation_free_command_line_still_parses(capsys):
    """The flag check passes values that look like flags (negative numbers), ``--flag=value``
    and nargs lists."""
    from seqreward.cli import build_parser
    from seqreward.cli_checks import check_flags

    parser = build_parser()
    check_flags(parser, ["train", "metaworld", "--seed=3", "--net-arch", "64", "32", "--tau", "-1"])
    check_flags(parser, ["diagnose", "--demo", "d.npy", "--factors", "0.1", "1", "--out", "x"])


def test_the_reward_flags_help_lists_the_valid_names_and_each_default_once():
    from seqreward.cli import build_parser

    parser = build_parser()
    train = parser._subparsers._group_actions[0].choices["train"]
    metaworld = train._subparsers._group_actions[0].choices["metaworld"]
    help_text = " ".join(metaworld.format_help().split())
    assert "One of: ot, dtw, sdtw, dtw+, sdtw+, temporal-ot, orca, nearest, env, auto." in help_text
    diagnose = parser._subparsers._group_actions[0].choices["diagnose"]
    text = " ".join(diagnose.format_help().split())
    assert "(default: every method)" in text and "(default: every method). (default" not in text


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"0,1\n2,3\n", "is a text file (CSV), not a .npy array; convert it once"),
        (b"PK\x03\x04rest", "is a zip archive (an .npz?)"),
    ],
)
def test_a_demo_that_is_not_an_npy_array_is_named_for_what_it_is(tmp_path, content, message):
    from seqreward.errors import UsageError
    from seqreward.experiments.diagnose import load_demo_array

    path = tmp_path / "demo.npy"
    path.write_bytes(content)
    with pytest.raises(UsageError, match="--demo: .*" + re.escape(message)):
        load_demo_array(path)


def _train_config(*args):
    from seqreward.cli import _train_config, build_parser
    from seqreward.registry import get_env

    args = build_parser().parse_args(["train", "metaworld", *args])
    return _train_config(get_env("metaworld"), args)


def test_train_takes_each_rewards_tuned_defaults_where_no_flag_sets_them():
    """``train metaworld --reward R`` runs R at its tuned temperature, not the config's one tau
    (ORCA at the CLI's old 0.1 paid door-open's learner ~1e-13 a return); a flag still wins and
    a given ``reward_options`` adds to the tuned one, key by key; ``--help`` says so."""
    assert _train_config("--reward", "orca").tau_reward == 0.3
    assert _train_config("--reward", "orca", "--tau-reward", "0.1").tau_reward == 0.1
    assert _train_config("--reward", "ot").tau_reward == 0.1  # tied at the config's default
    sdtw = _train_config("--reward", "sdtw+", "--set", "reward_options=open_end=true")
    assert sdtw.reward_options == {"gamma": 0.1, "open_end": True}
    assert _train_config().reward_options == {"gamma": 0.1}  # the config's default reward, sdtw+
    assert _train_config("--reward", "temporal-ot").reward_options == {"eps": 0.03}
    from seqreward.cli import build_parser

    train = build_parser()._subparsers._group_actions[0].choices["train"]
    metaworld = train._subparsers._group_actions[0].choices["metaworld"]
    assert "orca: tau_reward=0.3; sdtw+: gamma=0.1" in " ".join(metaworld.format_help().split())


def test_the_cli_defaults_are_tuned_and_never_a_flag_another_value_avoids():
    """Each Meta-World reward's CLI default temperature (its ``reward_defaults``, else the
    config's or the method's own) is one of the values that trained best in the tuning sweep
    (docs/metaworld/tuning.csv), and the committed diagnosis of that demo
    (docs/diagnosis/scores.csv) raises no flag on it that another tried value avoids."""
    from seqreward.envs.metaworld.run import MetaWorldConfig
    from seqreward.registry import get_env
    from seqreward.rewards import METHODS

    docs = Path(__file__).resolve().parents[1] / "docs"
    tuning = list(csv.DictReader((docs / "metaworld" / "tuning.csv").open()))
    diagnosed = [
        r
        for r in csv.DictReader((docs / "diagnosis" / "scores.csv").open())
        if r["sweep"].startswith("metaworld-tuning")
    ]
    tuned = get_env("metaworld").reward_defaults
    checked = set()
    for method, field in sorted({(r["method"], r["tuned"]) for r in tuning}):
        config = MetaWorldConfig(reward=method, **tuned.get(method, {}))
        rows = [r for r in tuning if (r["method"], r["tuned"]) == (method, field)]
        if field == "reward_options":  # "gamma=0.1": the option's name, then the default's value
            option = rows[0]["value"].split("=")[0]
            value = config.reward_options.get(option, METHODS[method].params.get(option))
            shown = f"{option}={value:g}"
        else:
            option, shown = field, f"{field}={getattr(config, field):g}"
        success = {f"{option}={float(r['value'].split('=')[-1]):g}": r for r in rows}
        best = max(float(r["final_success_steps"]) for r in rows)
        assert float(success[shown]["final_success_steps"]) == best, (method, shown)
        flags = {
            part: set(filter(None, r["flags"].split(";")))
            for r in diagnosed
            if r["method"] == method
            for part in r["temperature"].split(", ")[:1]
            if part.startswith(f"{option}=")
        }
        assert shown in flags, (method, shown, sorted(flags))
        avoided = [value for value, raised in flags.items() if raised < flags[shown]]
        assert not avoided, (method, shown, flags)
        checked.add(method)
    assert checked == {"orca", "ot", "dtw", "nearest", "temporal-ot", "sdtw+"}
