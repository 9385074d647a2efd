"""Subprocess smoke tests of the console script."""

import json
import subprocess
import sys
from pathlib import Path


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


def test_train_nav_writes_a_complete_run_directory(tmp_path):
    out = tmp_path / "run"
    result = run_cli(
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
    assert "final ordered success" in result.stdout
    for name in ("config.json", "metrics.csv", "model.zip", "trajectory.png", "policy.gif"):
        assert (out / name).is_file(), name
    assert list((out / "tb").rglob("events.out.tfevents.*"))
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steps"] == 640 and 0 <= summary["final_success"] <= 1
    header = (out / "metrics.csv").read_text().splitlines()[0]
    assert header.startswith("step,success,sequence_return")


def test_same_seed_same_metrics(tmp_path):
    for name in ("a", "b"):
        run_cli(
            "train",
            "nav",
            "--reward",
            "dtw+",
            "--steps",
            "320",
            "--seed",
            "5",
            "--out",
            str(tmp_path / name),
            "--no-progress",
        )
    metrics = [(tmp_path / n / "metrics.csv").read_text().splitlines() for n in ("a", "b")]
    strip = [[",".join(line.split(",")[:-1]) for line in m] for m in metrics]  # drop wall time
    assert strip[0] == strip[1]


def test_audit_shows_the_propositions(tmp_path):
    out = run_cli("audit", "nav", "--demo", "constant-pace", "--out", str(tmp_path)).stdout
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


def test_reward_library_imports_without_torch():
    code = "import sys, seqreward; assert 'torch' not in sys.modules, 'torch imported'"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_inspect_plots_and_tabulates_every_method(tmp_path):
    import numpy as np

    demo = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 1.0]])
    rollout = np.repeat(demo, 4, axis=0)
    np.save(tmp_path / "demo.npy", demo)
    np.save(tmp_path / "rollout.npy", rollout)
    out = tmp_path / "inspect"
    run_cli(
        "inspect",
        "--demo",
        str(tmp_path / "demo.npy"),
        "--rollout",
        str(tmp_path / "rollout.npy"),
        "--out",
        str(out),
    )
    lines = (out / "rewards.csv").read_text().splitlines()
    assert lines[0] == "step,ot,dtw,sdtw,dtw+,sdtw+,temporal-ot,orca" and len(lines) == 13
    assert (out / "inspect.png").stat().st_size > 10_000
    bad = run_cli("inspect", "--demo", "demo.gif", "--rollout", "x.npy", check=False)
    assert bad.returncode == 2 and "does not exist" in bad.stderr


def test_inspect_videos_with_the_visual_distance(tmp_path):
    from importlib import resources

    import numpy as np

    from seqreward.experiments.inspect import load_sequence, visual_cost

    gif = resources.files("seqreward.envs").joinpath("data/demos/left-arm-up/demo.gif")
    frames = load_sequence(Path(str(gif)))
    assert frames.dtype == np.uint8 and frames.shape == (10, 128, 128, 3)
    cost = visual_cost(frames, frames)
    # each frame is nearest to itself or a neighbour (consecutive demo frames are 1/10 apart)
    assert (np.abs(cost.argmin(axis=1) - np.arange(10)) <= 1).all()
    out = tmp_path / "inspect"
    result = run_cli("inspect", "--demo", "left-arm-out", "--rollout", str(gif), "--out", str(out))
    assert "visual distance" in result.stdout
    assert len((out / "rewards.csv").read_text().splitlines()) == 11
    assert (out / "inspect.png").stat().st_size > 10_000
