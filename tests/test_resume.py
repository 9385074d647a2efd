"""Kill and resume equals uninterrupted: a run killed by a real SIGKILL at a random point after a
checkpoint, then resumed from its files, ends with the metrics, replay buffer and final policy of
a run that was never stopped (same seed, same machine: bit for bit). The off-policy envs here;
nav's PPO is killed and resumed through its sweep (tests/test_sweep.py)."""

import csv
import os
import pickle
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from test_humanoid_training import recomputed_rewards
from test_metaworld import SMALL_LEARNER, cli_flags

WALL = ("wall_seconds", "steps_per_second")
HUMANOID = ["--n-envs", "2", "--steps", "960", "--learning-starts", "240"]
# 4 updates per rollout (2 envs x 120 steps = 240; Meta-World 2 x 63 = 126)
HUMANOID += ["--updates-per-step", "0.0167", "--eval-every", "480", "--eval-episodes", "1"]
HUMANOID += ["--eval-varied-episodes", "0", "--checkpoint-every", "240", "--no-progress"]
# Meta-World: the suite's small learner (126 steps a rollout), a checkpoint after each rollout,
# 4 rollouts
METAWORLD = [*cli_flags(SMALL_LEARNER), "--reward", "orca", "--steps", "504"]
METAWORLD += ["--learning-starts", "126", "--eval-every", "252", "--eval-episodes", "1"]
METAWORLD += ["--checkpoint-every", "126", "--no-progress"]


def start(env, out, args, cwd):
    command = [sys.executable, "-m", "seqreward.cli", "train", env, "--out", str(out), *args]
    return subprocess.Popen(
        command,
        cwd=cwd,
        env={**os.environ, "MUJOCO_GL": "egl"},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        preexec_fn=lambda: os.nice(10),  # the test's polling keeps up with the run it kills
    )


def checkpoint_steps(run: Path) -> int:
    try:
        return pickle.loads((run / "checkpoint" / "state.pkl").read_bytes())["num_timesteps"]
    except (FileNotFoundError, EOFError, pickle.UnpicklingError):
        return 0


def kill_after(process, run: Path, step: int) -> int:
    """SIGKILL ``process`` as soon as its checkpoint has reached ``step`` (``step`` is drawn at
    random by the caller; the process is frozen by SIGSTOP first, wherever it then is)."""
    deadline = time.time() + 1200  # a loaded 2-core machine runs a checkpoint in minutes
    while checkpoint_steps(run) < step and process.poll() is None and time.time() < deadline:
        time.sleep(0.05)
    assert process.poll() is None, process.stderr.read().decode()[-2000:]
    process.send_signal(signal.SIGSTOP)  # frozen wherever it is in the rollout after `step`
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert not (run / "summary.json").exists()
    return checkpoint_steps(run)


def metrics(run: Path) -> list[dict[str, str]]:
    with (run / "metrics.csv").open() as handle:
        return [{k: v for k, v in row.items() if k not in WALL} for row in csv.DictReader(handle)]


def files(run: Path) -> list[str]:
    return sorted(str(p.relative_to(run)) for p in run.rglob("*") if "tb" not in p.parts)


def assert_same_buffer(a: Path, b: Path) -> None:
    first = pickle.loads((a / "checkpoint" / "replay_buffer.pkl").read_bytes())
    second = pickle.loads((b / "checkpoint" / "replay_buffer.pkl").read_bytes())
    assert first.pos == second.pos and first.full == second.full
    for name in ("observations", "next_observations", "actions", "rewards", "dones", "labelled"):
        np.testing.assert_array_equal(getattr(first, name), getattr(second, name), err_msg=name)


def policy_arrays(run: Path, algo: str) -> list[np.ndarray]:
    if algo == "ddpg":
        from stable_baselines3 import TD3

        model = TD3.load(run / "model.zip", device="cpu")  # actor, critics and both targets
        return [t.detach().numpy() for t in model.policy.state_dict().values()]
    if algo == "crossq":
        import jax
        from sbx import CrossQ

        policy = CrossQ.load(run / "model.zip", device="cpu").policy
        states = (policy.actor_state.params, policy.qf_state.params, policy.qf_state.batch_stats)
        return [np.asarray(leaf) for leaf in jax.tree_util.tree_leaves(states)]
    from stable_baselines3 import SAC

    model = SAC.load(run / "model.zip", device="cpu")
    return [t.detach().numpy() for t in model.policy.state_dict().values()]


def compare(env: str, args: list[str], algo: str, tmp_path: Path, kill_step: int, buffer: bool):
    from seqreward.cli import main

    whole, killed = tmp_path / "whole", tmp_path / "killed"
    # Only the killed run has a process of its own: the uninterrupted run and the resume run in
    # this one (torch, SBX and the env imported once per test process, CrossQ's steps compiled
    # once: ~10 s of CPU less per process), the resume from nothing but the killed run's files.
    # The uninterrupted run goes first, not beside the killed one: that finds its compiled
    # CrossQ steps in JAX's persistent cache (tests/hygiene.py) instead of compiling them again.
    assert main(["train", env, "--out", str(whole), *args]) == 0
    process = start(env, killed, args, tmp_path)
    killed_at = kill_after(process, killed, kill_step)
    steps = int(args[args.index("--steps") + 1])
    assert kill_step <= killed_at < steps  # killed with training left, not only the summary
    assert main(["train", env, "--out", str(killed), "--resume", str(killed), "--no-progress"]) == 0
    assert metrics(killed) == metrics(whole)  # every evaluation once, with the same numbers
    assert files(killed) == files(whole)  # the same artefacts (model, media, summary, ...)
    if buffer:
        assert_same_buffer(killed, whole)
    for x, y in zip(policy_arrays(killed, algo), policy_arrays(whole, algo), strict=True):
        np.testing.assert_array_equal(x, y)


@pytest.mark.slow
def test_a_killed_humanoid_run_resumes_to_the_uninterrupted_result(tmp_path):
    """SAC; CrossQ's own resume (its JAX key, batch-norm statistics) is the Meta-World test's,
    and both envs train through the same OffPolicyRun (a humanoid CrossQ variant here cost the
    suite ~45 s of the 300 it may take, cold)."""
    algo = "sac"
    kill_step = random.Random(algo).choice([480, 720])  # a checkpoint, then 240 steps or more
    compare("humanoid", [*HUMANOID, "--algo", algo], algo, tmp_path, kill_step, buffer=True)
    # every stored reward recomputed from the stored next observations: the env's stability
    # reward plus the SDTW+ reward of its episode's geoms (mutation tried: the episode rewards
    # written one step late into the buffer fails here; the sign-and-mean check it replaces
    # passed)
    from seqreward.envs.humanoid import HumanoidRun
    from seqreward.training.resume import resume_config

    stored = pickle.loads((tmp_path / "whole" / "checkpoint" / "replay_buffer.pkl").read_bytes())
    assert stored.full and stored.labelled.all()
    expected = recomputed_rewards(stored, resume_config(HumanoidRun, tmp_path / "whole"))
    # within 1e-4 of rewards near 1 (one of 960 differed by 3e-5 in a CrossQ run, when this
    # test had one; the late mutation moves them by up to 0.08)
    np.testing.assert_allclose(stored.rewards, expected, rtol=0, atol=1e-4)


@pytest.mark.slow
def test_a_killed_metaworld_crossq_run_resumes_to_the_uninterrupted_result(tmp_path):
    """CrossQ on button-press killed after its checkpoint at 126 or 252 (of 504): the resumed
    run's evaluations, files, replay buffer and weights (actor, critics, batch-norm statistics)
    are the uninterrupted run's, bit for bit. Mutation tried: SBX's JAX key not restored on
    resume (``_set_rng_state`` leaves ``model.key`` as loading reseeded it): fails here."""
    pytest.importorskip("sbx")
    kill_step = random.Random("metaworld-crossq").choice([126, 252])
    args = [*METAWORLD, "--algo", "crossq"]
    compare("metaworld", args, "crossq", tmp_path, kill_step, buffer=True)


@pytest.mark.slow
def test_a_killed_metaworld_ddpg_run_resumes_past_the_reward_switch_to_the_uninterrupted_result(
    tmp_path,
):
    """ORCA's learner (DDPG, 3-step returns, LayerNorm trunk) with TemporalOT for 252 steps,
    then ORCA with 6 critic-only updates: killed after the checkpoint at 252 (the switch) or
    378 (after the restarted warm-up, before the critic-only updates), resumed to 504. The
    same evaluations, files, 3-step buffer (actions: the exploration noise of every step,
    after the resume too), weights of the actor, critics and both targets, the noise's std
    and the critic-only updates left. Mutation tried: the critic-only count left out of the
    saved model (``_excluded_save_params``; the resume starts with none left): fails here.
    Killed at 378, it also holds that a resume past the switch keeps the final reward: one that
    went back to TemporalOT, or lost ORCA's scale, would change the evaluations and the buffer."""
    from stable_baselines3 import TD3

    kill_step = random.Random("metaworld-ddpg").choice([252, 378])
    args = [*METAWORLD, "--algo", "ddpg", "--trunk-width", "16", "--n-step-returns", "3"]
    args += ["--pretrain-reward", "temporal-ot", "--pretrain-steps", "252"]
    args += ["--switch-critic-updates", "6"]
    compare("metaworld", args, "ddpg", tmp_path, kill_step, buffer=True)
    models = [TD3.load(tmp_path / run / "model.zip", device="cpu") for run in ("whole", "killed")]
    assert [m.critic_only_updates for m in models] == [2, 2]  # 6 asked, 4 done by step 504
    for a, b in zip(models[0].action_noise.noises, models[1].action_noise.noises, strict=True):
        np.testing.assert_array_equal(a._sigma, b._sigma)
    stored = pickle.loads((tmp_path / "killed" / "checkpoint" / "replay_buffer.pkl").read_bytes())
    assert (stored.n_steps, stored.gamma) == (3, 0.99)
