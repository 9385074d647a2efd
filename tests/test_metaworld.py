"""Meta-World v3 under MuJoCo 4: the compatibility fixes, ORCA's episodes and demonstrations,
the success metric, and a run through the registry."""

import csv
import itertools
import json
from pathlib import Path

import numpy as np
import pytest

from seqreward.envs.metaworld import demos as mw_demos
from seqreward.envs.metaworld import env as mw  # metaworld is installed by scripts/ensure-venv.sh


def test_episodes_follow_orcas_setting():
    env = mw.MetaWorldSequenceEnv("lever-pull", seed=0)
    obs, info = env.reset(seed=7)
    assert obs.shape == (40,) and obs[-1] == 0.0
    np.testing.assert_array_equal(obs[:39], info["state"].astype(np.float32))
    raw = mw.make_task_env("lever-pull", 0)  # the same task unwrapped: the reward's truth
    raw.seed(7)
    raw.reset()
    actions = np.random.default_rng(0).uniform(-1, 1, (88, 4))
    steps, done, rewards = 0, False, []
    while not done:
        obs, reward, done, truncated, info = env.step(actions[steps])
        # Meta-World's own reward of the repeated simulator steps, summed (175 = 87 x 2 + 1)
        expected = sum(raw.step(actions[steps])[1] for _ in range(1 if steps == 87 else 2))
        assert reward == pytest.approx(expected, rel=1e-12) and not truncated
        rewards.append(reward)
        steps += 1
        np.testing.assert_array_equal(
            info["frame"],
            np.concatenate([info["state"][0:3], info["state"][4:7], info["state"][11:14]]),
        )
    assert steps == 88 == mw.agent_steps("lever-pull")  # ceil(175 / 2)
    assert 0 < max(rewards) <= 20  # 0 .. 10 per simulator step, two per agent step
    assert env._sim_t == 175 and obs[-1] == pytest.approx(1.0)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(4))
    first, _ = env.reset(seed=7)
    again, _ = env.reset(seed=7)
    other, _ = env.reset(seed=8)
    np.testing.assert_array_equal(first, again)  # reset(seed) reseeds the placement
    assert not np.array_equal(first[4:7], other[4:7])  # another seed, another placement


def test_orcas_misaligned_indices_and_the_random_procedure():
    assert mw_demos.demo_indices("button-press", 63, "medium") == [*range(15), 31, 43, 44]
    assert len(mw_demos.demo_indices("door-lock", 63, "medium")) == 25
    assert len(mw_demos.demo_indices("window-open", 63, "medium")) == 20
    assert mw_demos.demo_indices("push", 63, "none") == list(range(63))
    success = np.zeros(63, dtype=bool)
    success[40:] = True  # successful from frame 40: the cut comes 7 frames (10%) later
    fast = mw_demos.demo_indices("push", 63, "fast", sections=5, seed=0, success=success)
    assert max(fast) < 47 and fast == sorted(fast) and len(fast) < 47
    slow = mw_demos.demo_indices("push", 63, "slow", sections=5, seed=0, success=success)
    assert sorted(set(slow)) == list(range(47)) and len(slow) >= 2 * 47  # every frame repeated
    one = mw_demos.demo_indices("push", 63, "slow", sections=1, seed=3, success=success)
    counts = np.bincount(one)
    assert set(range(47)) == set(one) and 10 >= (counts > 1).sum() >= 9  # one section of five
    with pytest.raises(ValueError, match="sections"):
        mw_demos.demo_indices("push", 63, "fast", sections=6, success=success)


def test_the_shipped_demos_are_the_scripted_rollouts():
    states, success = mw_demos.aligned_demo("door-close")
    rollout = mw_demos.scripted_rollout("door-close", seed=0, render_size=None)
    np.testing.assert_allclose(states, rollout["states"][::2], atol=1e-9)
    np.testing.assert_array_equal(success, rollout["success"][::2])
    info = json.loads((mw_demos.shipped_demo_dir("door-close") / "demo.json").read_text())
    assert info["frames"] == 63 and info["first_success"] == int(np.argmax(success))


class ScriptedModel:
    """An SB3-like ``predict`` that plays the scripted policy on the observations' states."""

    def __init__(self, task):
        self.policy = mw.scripted_policy(task)

    def predict(self, obs, deterministic=True):
        actions = [np.clip(self.policy.get_action(o[:39].astype(np.float64)), -1, 1) for o in obs]
        return np.stack(actions), None


# The one small CrossQ of every Meta-World test that trains one (here and tests/test_resume.py):
# the same shapes and settings, so XLA compiles its steps once per suite (JAX's persistent
# cache, tests/hygiene.py; a process reuses its own), and saving it is cheap (SB3 writes a repr
# of every parameter into the model: ~1.5 s a save at the default 256 wide). 2 envs x 63 steps
# = 126 a rollout, 4 updates a rollout.
SMALL_LEARNER = {
    "task": "button-press",
    "n_envs": 2,
    "batch_size": 32,
    "net_arch": [32, 32],
    "crossq_critic_width": 32,
    "updates_per_step": 4 / 126,
}


def cli_flags(settings: dict) -> list[str]:
    """``{"net_arch": [32, 32], ...}`` -> ``["--net-arch", "32", "32", ...]``."""
    flags = []
    for key, value in settings.items():
        flags += [
            f"--{key.replace('_', '-')}",
            *map(str, value if isinstance(value, list) else [value]),
        ]
    return flags


def _pretrain_config(**overrides):
    from seqreward.envs.metaworld.run import MetaWorldConfig

    # TemporalOT for two rollouts, then ORCA for two
    settings = {
        **SMALL_LEARNER,
        "reward": "orca",
        "pretrain_reward": "temporal-ot",
        "pretrain_steps": 252,
        "steps": 504,
        "learning_starts": 126,
        "eval_every": 252,
        "eval_episodes": 1,
        "checkpoint_every": 126,
    }
    return MetaWorldConfig(**{**settings, **overrides})


@pytest.mark.slow
def test_pretraining_switches_the_reward_and_starts_a_fresh_buffer(tmp_path):
    """ORCA's "ORCA+TOT": after 252 TemporalOT steps the buffer holds only the 252 ORCA steps
    that followed (126 per env), each with the ORCA reward of its own episode, recomputed from
    the stored observations (the new reward's first episode fixing its scale), and the random
    warm-up restarted at the switch (learning_starts = 252 + 126)."""
    import pickle

    from seqreward.envs.metaworld.env import learner_frame
    from seqreward.envs.metaworld.run import MetaWorldRun, demonstration, sequence_reward_fn

    config = _pretrain_config()
    MetaWorldRun(config, tmp_path / "run", progress=False).run()
    checkpoint = tmp_path / "run" / "checkpoint"
    buffer = pickle.loads((checkpoint / "replay_buffer.pkl").read_bytes())
    assert not buffer.full and buffer.pos == 126 and buffer.labelled[:126].all()
    frames = learner_frame(buffer.next_observations[:126, :, :39])  # (126, envs, 9)
    episodes = frames.transpose(1, 0, 2).reshape(2, 2, 63, 9)  # (env, episode, step, 9)
    orca = sequence_reward_fn(config, demonstration(config))
    for k in range(2):  # the rollouts in order: each env's k-th episode ends at the same step
        expected = orca(episodes[:, k])  # env 0's first episode fixes ORCA's scale
        stored = buffer.rewards[63 * k : 63 * (k + 1)].T
        np.testing.assert_allclose(stored, expected, rtol=1e-5, atol=1e-6)
    temporal = sequence_reward_fn(config, demonstration(config), "temporal-ot")
    assert not np.allclose(temporal(episodes[:, 0]), orca(episodes[:, 0]))  # a real switch
    state = pickle.loads((checkpoint / "state.pkl").read_bytes())
    assert state["episode_scale"] == orca.episode_scale  # the final reward's, kept for resumes
    from sbx import CrossQ

    assert CrossQ.load(checkpoint / "model.zip").learning_starts == 252 + 126


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"pretrain_reward": "nope"}, "unknown pretrain_reward"),
        ({"pretrain_reward": "orca"}, "pretrain_reward is the run's reward"),
        ({"pretrain_steps": 200}, r"multiple of one rollout \(126.*e\.g\. 252"),
        ({"pretrain_steps": 504}, "between 0 and steps"),
    ],
)
def test_bad_pretraining_is_refused_with_the_fix(overrides, message):
    from seqreward.errors import UsageError

    with pytest.raises(UsageError, match=message):
        _pretrain_config(**overrides)


def test_ddpg_is_orcas_learner_with_n_step_returns_and_a_decaying_exploration(tmp_path):
    """algo ddpg: TD3's machinery with twin critics, the actor updated every step, target noise
    0.1 clipped at 0.3, a LayerNorm trunk per network, 3-step returns in the sequence buffer,
    and the action noise's std set before each rollout from the linear schedule."""
    import pickle

    from stable_baselines3 import TD3

    from seqreward.envs.metaworld.run import MetaWorldRun
    from seqreward.training.ddpg import LayerNormTrunk

    config = _pretrain_config(
        algo="ddpg",
        reward="sdtw+",
        pretrain_reward=None,
        pretrain_steps=0,
        steps=378,
        n_step_returns=3,
        gamma=0.9,
        trunk_width=50,
        net_arch=[64, 64],
        eval_every=378,
    )
    summary = MetaWorldRun(config, tmp_path / "run", progress=False).run()
    assert summary["algo"] == "ddpg" and summary["steps"] == 378
    model = TD3.load(tmp_path / "run" / "model.zip", device="cpu")
    assert model.policy_delay == 1 and len(model.critic.q_networks) == 2
    assert (model.target_policy_noise, model.target_noise_clip) == (0.1, 0.3)
    trunks = [model.actor.features_extractor, model.critic.features_extractor]
    assert all(isinstance(t, LayerNormTrunk) and t.features_dim == 50 for t in trunks)
    assert trunks[0] is not trunks[1]  # DrQ-v2: each network its own trunk
    # the last rollout started at step 252 of 378: std 0.4 + (0 - 0.4) x 252 / 378
    for noise in model.action_noise.noises:  # one per env
        np.testing.assert_allclose(noise._sigma, np.full(4, 0.4 * (1 - 252 / 378)))
    buffer = pickle.loads((tmp_path / "run" / "checkpoint" / "replay_buffer.pkl").read_bytes())
    assert (buffer.n_steps, buffer.gamma) == (3, 0.9)
    with pytest.raises(ValueError, match="trunk_width is DDPG's LayerNorm trunk"):
        _pretrain_config(trunk_width=50)  # crossq


def test_the_exploration_schedule_is_linear_per_phase_and_restarts_at_a_switch():
    from types import SimpleNamespace

    from stable_baselines3.common.noise import NormalActionNoise

    from seqreward.training.common import exploration_schedule

    model = SimpleNamespace(
        num_timesteps=0, action_noise=NormalActionNoise(np.zeros(2), np.ones(2))
    )
    callback = exploration_schedule(0.4, 0.0, [(0, 100), (100, 300)])
    callback.init_callback(model)
    seen = {}
    for step in (0, 50, 100, 250, 400, 1000):
        model.num_timesteps = step
        callback.on_rollout_start()
        seen[step] = model.action_noise._sigma.tolist()
    expected = {0: 0.4, 50: 0.2, 100: 0.4, 250: 0.2, 400: 0.0, 1000: 0.0}
    assert seen == {step: [pytest.approx(std)] * 2 for step, std in expected.items()}


def test_ddpg_trains_its_critics_alone_after_the_switch_and_a_resume_finishes_them(tmp_path):
    """ORCA's critic-only updates after the reward switch: 6 asked for, 4 done by step 504
    (one rollout of updates after the restarted warm-up): the actor and both target networks
    are those of the checkpoint at 378, the critics moved, and the 2 left are saved."""
    import torch
    from stable_baselines3 import TD3

    from seqreward.envs.metaworld.run import MetaWorldRun

    settings = {"algo": "ddpg", "net_arch": [32, 32], "switch_critic_updates": 6}
    run = tmp_path / "run"
    MetaWorldRun(_pretrain_config(steps=378, **settings), run, progress=False).run()
    before = TD3.load(run / "model.zip", device="cpu")  # updated at 252, then the warm-up
    assert before.critic_only_updates == 6
    MetaWorldRun(_pretrain_config(steps=504, **settings), run, progress=False).run(resume=True)
    after = TD3.load(run / "model.zip", device="cpu")
    assert after.critic_only_updates == 2 and after._n_updates == before._n_updates + 4

    def same(a, b) -> bool:
        pairs = zip(a.state_dict().values(), b.state_dict().values(), strict=True)
        return all(torch.equal(x, y) for x, y in pairs)

    for name in ("actor", "actor_target", "critic_target"):
        assert same(getattr(before, name), getattr(after, name)), name
    assert not same(before.critic, after.critic)
    with pytest.raises(ValueError, match="switch_critic_updates are DDPG's critic-only"):
        _pretrain_config(switch_critic_updates=6)  # crossq


def test_reference_policies_are_the_expert_its_stopped_copies_and_a_still_hand():
    expert, expert_steps = mw.policy_episode("button-press", 3)
    held, held_steps = mw.policy_episode("button-press", 3, hold_after=12)
    still, still_steps = mw.policy_episode("button-press", 3, hold_after=0)
    other, _ = mw.policy_episode("button-press", 4)
    assert expert.shape == (63, 9) and expert_steps > 0 and held_steps == still_steps == 0
    np.testing.assert_array_equal(held[:12], expert[:12])  # the same placement and actions
    for frames in (held[12:], still):  # then the hand stays (within 2 cm over 50 steps)
        assert np.abs(frames[:, :3] - frames[0, :3]).max() < 0.02
    assert np.abs(expert[:, :3] - expert[0, :3]).max() > 0.05
    assert not np.allclose(other[0, 3:6], expert[0, 3:6])  # another seed: another placement
    with pytest.raises(ValueError, match="hold_after must be >= 0"):
        mw.policy_episode("button-press", 3, hold_after=-1)
    # reference_episodes simulates each scripted, stopped or random episode once per process
    # (the audit and its diagnosis share them): what it returns is a fresh simulation's
    found = mw_demos.reference_episodes("button-press", [3, 4], holds=(0, 12))
    again = mw_demos.reference_episodes("button-press", [3, 4], holds=(12,))
    held_4, _ = mw.policy_episode("button-press", 4, hold_after=12)
    np.testing.assert_array_equal(found[mw_demos.policy_name(12)][0], np.stack([held, held_4]))
    np.testing.assert_array_equal(found[mw_demos.policy_name(0)][0][0], still)
    np.testing.assert_array_equal(
        found[mw_demos.policy_name()][0], again[mw_demos.policy_name()][0]
    )
    random = found[mw_demos.policy_name(random_actions=True)][0][1]
    np.testing.assert_array_equal(
        random, mw.policy_episode("button-press", 4, random_actions=True)[0]
    )
    assert list(found[mw_demos.policy_name()][1]) == [
        expert_steps,
        mw.policy_episode("button-press", 4)[1],
    ]


def test_rank_policies_returns_hand_discounted_sums_in_order():
    from seqreward.evaluation.audit import rank_policies

    rng = np.random.default_rng(0)
    episodes = {"a": rng.random((2, 5, 3)), "b": rng.random((2, 5, 3)) + 0.5}
    success = {"a": np.array([1.0, 3.0]), "b": np.array([0.0, 0.0])}
    rewards = {"first coordinate": lambda f: f[..., 0], "minus it": lambda f: -f[..., 0]}
    rows = rank_policies(rewards, episodes, success, discount=0.9)

    def hand_return(frames):
        return [sum(0.9**t * frames[n, t, 0] for t in range(5)) for n in range(2)]

    got = {(r.reward, r.policy): r for r in rows}
    for policy, frames in episodes.items():
        mean = np.mean(hand_return(frames))
        assert got[("first coordinate", policy)].mean_return == pytest.approx(mean)
        assert got[("minus it", policy)].mean_return == pytest.approx(-mean)
    assert [(r.reward, r.policy, r.rank) for r in rows] == [
        ("first coordinate", "b", 1),
        ("first coordinate", "a", 2),
        ("minus it", "a", 1),
        ("minus it", "b", 2),
    ]
    assert got[("minus it", "a")].success == 2.0 and got[("minus it", "a")].episodes == 2


def test_audit_scores_a_trained_runs_policy_on_the_episodes_its_evaluation_plays(tmp_path, capsys):
    """--policy-runs: the audit's "learned" row is the run's final policy, played one
    placement at a time (policy_episode); the run's own evaluation plays the same placements
    vectorised. The audit's return must be the hand-discounted reward of those episodes."""
    import dataclasses

    from seqreward.cli import main
    from seqreward.envs.metaworld.run import (
        EVAL_SEED,
        MetaWorldConfig,
        MetaWorldRun,
        demonstration,
        sequence_reward_fn,
    )
    from seqreward.training.off_policy import off_policy_class

    run_dir = tmp_path / "run"
    argv = ["train", "metaworld", *cli_flags(SMALL_LEARNER), "--reward", "orca", "--steps", "504"]
    argv += ["--learning-starts", "252", "--eval-episodes", "1", "--out", str(run_dir)]
    assert main([*argv, "--no-progress"]) == 0
    seeds = f"{EVAL_SEED},{EVAL_SEED + 1}"
    argv = ["audit", "metaworld", "--task", "button-press", "--methods", "orca", "--seeds", seeds]
    argv += ["--holds", "0", "--policy-runs", str(run_dir), "--no-progress", "--out", str(tmp_path)]
    assert main(argv) == 0
    rows = {r["policy"]: r for r in csv.DictReader((tmp_path / "audit.csv").open())}
    learned = rows["learned: orca seed 0"]

    config = MetaWorldConfig(task="button-press", reward="orca", eval_episodes=2)
    model = off_policy_class(config.algo).load(run_dir / "model.zip")
    episodes = MetaWorldRun(config, tmp_path / "eval").episodes(model, 2)
    reward = sequence_reward_fn(
        dataclasses.replace(config, first_episode_scale=None), demonstration(config)
    )
    returns = reward(episodes["frames"]) @ 0.99 ** np.arange(episodes["frames"].shape[1])
    assert float(learned["mean_return"]) == pytest.approx(returns.mean(), rel=1e-6)
    assert float(learned["success"]) == episodes["success"].sum(axis=1).mean()
    # the audit ends with the diagnosis: a 504-step policy never succeeds, so it is ranked among
    # the failing references there (a reward paying it more would not rank the expert first)
    assert learned["success"] == "0.0"
    diagnosis = [r for r in csv.DictReader((tmp_path / "diagnosis.csv").open())]
    mine = [r for r in diagnosis if r["reference"] == "learned: orca seed 0"]
    assert mine and {r["role"] for r in mine} == {"fails"} and all(r["rank"] for r in mine)
    capsys.readouterr()
    assert main([*argv[:3], "door-close", *argv[4:]]) == 2  # a button-press run, a door-close audit
    assert "is a button-press run; the audit is of door-close" in capsys.readouterr().err


def test_audit_metaworld_orca_pays_the_expert_and_never_a_still_hand(tmp_path, capsys):
    """ORCA's coverage reward needs the last demo frames reached (its paper's point): a hand
    that never moves earns almost nothing, the expert the most. The command writes its files."""
    from seqreward.cli import main

    argv = ["audit", "metaworld", "--task", "button-press", "--methods", "orca", "ot"]
    argv += ["--seeds", "1,2", "--holds", "0", "--option", "ot:tau=0.05,0.2", "--no-progress"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    rows = list(csv.DictReader((tmp_path / "audit.csv").open()))
    assert len(rows) == 3 * 3 and {r["reward"] for r in rows} == {
        "orca",
        "ot (tau=0.05)",
        "ot (tau=0.2)",
    }
    orca = {r["policy"]: r for r in rows if r["reward"] == "orca"}
    assert orca["scripted expert"]["rank"] == "1"
    assert float(orca["never moves"]["mean_return"]) < 0.01 * float(
        orca["scripted expert"]["mean_return"]
    )
    assert float(orca["scripted expert"]["success"]) > 0 and orca["never moves"]["success"] == "0.0"
    assert (tmp_path / "audit.png").is_file() and (tmp_path / "audit_summary.csv").is_file()
    out = capsys.readouterr().out
    # then `seqreward diagnose metaworld`'s diagnosis of the same task, seeds and rewards
    assert "orca" in out and "Diagnosis (`seqreward diagnose metaworld`'s" in out
    diagnosed = list(csv.DictReader((tmp_path / "diagnosis.csv").open()))
    assert {r["method"] for r in diagnosed} == {"orca", "ot"}
    assert {r["reference"] for r in diagnosed} >= {"scripted expert", "never moves"}
    for bad, message in (
        (["--option", "gamma=5"], "--option expects METHOD:KEY=VALUE"),
        (["--option", "sdtw+:gamma=5"], "not among the audited methods"),
        (["--holds", "-1"], "--holds must be agent steps >= 0"),
    ):
        assert main([*argv[:6], *bad, "--no-progress"]) == 2
        assert message in capsys.readouterr().err


# ORCA's "medium" indices as REFERENCE-FACTS.md lists them (read from the release), typed anew
FACTS_MEDIUM = {
    "button-press": [*range(15), 31, 43, 44],
    "door-close": [*range(15), 31, 43, 44],
    "window-open": [*range(5), *range(26, 38), 49, 50, 51],
    "door-lock": [*range(20), 28, 29, 30, 61, 62],
}


def test_every_tasks_medium_indices_are_the_releases_and_fit_its_episode():
    """Mutation tried: door-close's 31 -> 30 in MEDIUM_INDICES (fails here, and passed the
    file before); the four listed tasks exactly, every task strictly increasing below its
    episode length, starting with a normal-speed stretch of consecutive frames."""
    for task, indices in FACTS_MEDIUM.items():
        assert mw_demos.demo_indices(task, 63, "medium") == indices, task
    for task in mw.ORCA_TASKS:
        length = mw.agent_steps(task)
        indices = mw_demos.demo_indices(task, length, "medium")
        assert all(0 <= i < length for i in indices) and 17 <= len(indices) <= 25, task
        assert all(np.diff(indices) > 0), task
        stretch = next(k for k in range(1, len(indices)) if indices[k] != indices[k - 1] + 1)
        assert stretch >= 5 and max(np.diff(indices)) >= 5, task  # normal speed, then skips
    with pytest.raises(Exception, match="ORCA's indices need more"):
        mw_demos.demo_indices("door-lock", 62, "medium")


def _sections(indices, bounds):
    """Split a fast/slow demo's indices into its five sections (by the frames they hold)."""
    return [[i for i in indices if lo <= i < hi] for lo, hi in itertools.pairwise(bounds)]


@pytest.mark.parametrize("sections", [1, 3, 5])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fast_and_slow_warp_exactly_the_drawn_sections_by_orcas_factors(sections, seed):
    """A 63-frame demo successful from frame 40 is cut at 47 (7 = 10% successful frames in a
    row) and split at 0, 9, 19, 28, 38, 47 (hand-computed). fast: each warped section is
    every k-th frame of it from its first, k in {2, 4, 6, 8, 10}, the others whole; slow:
    every frame of a warped section repeated 1-5 extra times (2-6 copies), the others once;
    exactly ``sections`` sections warped. Mutations tried: fast's factors [2, 4, 6, 8, 10] ->
    [2, 3, 4, 6, 8]; slow's extra copies rng.integers(1, 6) -> rng.integers(0, 6); the cut
    one frame later (end = start + run + 1): each fails here."""
    success = np.zeros(63, dtype=bool)
    success[40:] = True
    bounds = [0, 9, 19, 28, 38, 47]
    fast = mw_demos.demo_indices("push", 63, "fast", sections=sections, seed=seed, success=success)
    slow = mw_demos.demo_indices("push", 63, "slow", sections=sections, seed=seed, success=success)
    warped_fast = warped_slow = 0
    for k, (part_f, part_s) in enumerate(
        zip(_sections(fast, bounds), _sections(slow, bounds), strict=True)
    ):
        whole = list(range(bounds[k], bounds[k + 1]))
        if part_f != whole:
            assert any(part_f == whole[::step] for step in (2, 4, 6, 8, 10)), (k, part_f)
            warped_fast += 1
        counts = [part_s.count(i) for i in whole]
        assert sorted(set(part_s)) == whole and part_s == sorted(part_s)
        if counts != [1] * len(whole):
            assert all(2 <= c <= 6 for c in counts), (k, counts)
            warped_slow += 1
    assert fast == sorted(fast) and slow == sorted(slow)
    assert max(fast) < 47 and max(slow) == 46
    assert warped_slow == sections
    assert warped_fast == sections  # no drawn factor leaves a 9-10 frame section whole


# Simulator steps to the scripted policy's first success (seeds 0, 1) under MuJoCo 4.1.0 with
# this project's patch, measured once. REFERENCE-FACTS.md: under MuJoCo 3.3.0 all ten succeed
# within 55-91 steps; here seven do, and window-open (seed 0), basketball (seed 1) and door-lock
# come later (docs/RESULTS.md: 57-118 on seed 0, MuJoCo 3.7's weld-constraint Coriolis term).
FIRST_SUCCESS = {
    "button-press": (61, 65),
    "door-close": (58, 74),
    "door-open": (72, 84),
    "window-open": (92, 84),
    "lever-pull": (74, 89),
    "hand-insert": (61, 60),
    "push": (64, 68),
    "basketball": (89, 102),
    "stick-push": (72, 69),
    "door-lock": (119, 118),
}
LATER_THAN_MUJOCO_3 = {"window-open", "basketball", "door-lock"}


@pytest.mark.parametrize("task", list(mw.ORCA_TASKS))
def test_the_mujoco_4_patch_on_each_task_welds_zeroes_and_succeeds_on_time(task):
    """The patch on all ten tasks: every weld row metaworld's (anchor 0, pose 0, quaternion
    (-1, 0, 0, 0), torque scale 5, MuJoCo 4's 12th value 0) after a reset; the thermos' own
    slide dofs (stick-push) at rest after each reset; the scripted policy's first success
    within 3 simulator steps of the measured one on two seeds, and (but for the three tasks
    noted above) within the facts' 55-91. Mutations tried: torque scale 5 -> 1 in the patch's
    weld row; the 12th value set to 1; the thermos' velocity zeroed at its qpos address, as
    metaworld's own qvel[16:18] (stick-push's first success moves from 72 to 31): each fails."""
    import mujoco

    env = mw.MetaWorldSequenceEnv(task, seed=0)
    expected = np.zeros(env.env.model.eq_data.shape[1])
    expected[6], expected[10] = -1.0, 5.0
    for seed in (0, 1):
        env.reset(seed=seed)
        model, data = env.env.model, env.env.data
        welds = [i for i in range(model.neq) if model.eq_type[i] == mujoco.mjtEq.mjEQ_WELD]
        assert welds and all(np.array_equal(model.eq_data[i], expected) for i in welds)
        if task == "stick-push":
            for name in ("obj_slidex", "obj_slidey"):
                assert data.qvel[model.jnt_dofadr[mujoco.mj_name2id(model, 3, name)]] == 0.0
        env.step(np.ones(4))  # the next reset starts from a moved hand
    env.close()
    for seed, expected_step in enumerate(FIRST_SUCCESS[task]):
        rollout = mw_demos.scripted_rollout(task, seed=seed, render_size=None)
        assert rollout["states"].shape == (mw.TASKS[task][0], 39)
        success = rollout["success"]
        first = int(np.argmax(success)) + 1 if success.any() else None
        assert first is not None and abs(first - expected_step) <= 3, (task, seed, first)
        if task not in LATER_THAN_MUJOCO_3:
            assert 55 <= first <= 91


def _hand_scripted_episode(task, seed, delay=0):
    """The scripted policy on metaworld's raw v3 env, written out: placements from the env's
    own RNG seeded ``seed``, each action (from the float32 state, as a learner observes it)
    held for 2 simulator steps, 125 of them in all (the 63rd agent step runs one), success
    read after each agent step's last simulator step; the first ``delay`` agent steps the
    zero action (the hand waits). Returns the (63, 9) frames, the (63,) success flags and the
    (63,) rewards: Meta-World's own, summed over each agent step's simulator steps."""
    import metaworld  # noqa: F401
    from metaworld import policies
    from metaworld.env_dict import ALL_V3_ENVIRONMENTS_GOAL_OBSERVABLE as ENVS

    mw.apply_mujoco_fixes()
    env = ENVS[f"{task}-v3-goal-observable"](seed=seed)
    env._freeze_rand_vec, env.seeded_rand_vec, env.max_path_length = False, True, 10_000
    env.seed(seed)
    state, _ = env.reset()
    policy = policies.ENV_POLICY_MAP[f"{task}-v3"]()
    frames, success, rewards, sim = [], [], [], 0
    while sim < 125:
        action = np.clip(policy.get_action(state.astype(np.float32).astype(np.float64)), -1, 1)
        if len(frames) < delay:
            action = np.zeros(4)
        reward = 0.0
        for _ in range(min(2, 125 - sim)):
            state, sim_reward, _, _, info = env.step(action)
            reward += sim_reward
            sim += 1
        rewards.append(reward)
        frames.append(np.concatenate([state[0:3], state[4:7], state[11:14]]))
        success.append(bool(info["success"]))
    env.close()
    return np.array(frames), np.array(success), np.array(rewards)


class DelayedScriptedModel(ScriptedModel):
    """The scripted policy after ``delays[k]`` agent steps of the zero action in episode k
    (the time step is the observation's last entry)."""

    def __init__(self, task, delays):
        super().__init__(task)
        self.delays = delays

    def predict(self, obs, deterministic=True):
        actions, _ = super().predict(obs, deterministic)
        for k, o in enumerate(obs):
            if round(float(o[-1]) * 63) < self.delays[k]:
                actions[k] = 0.0
        return actions, None


def test_evaluation_equals_a_hand_written_loop_over_the_raw_env(tmp_path):
    """evaluate() against the scripted policy played by hand on metaworld's own env at the
    documented evaluation placements (seeds 10,000 + k), delayed by 33, 0 and 40 agent steps
    (successful at the last step only, from step 29 on, never): the same success steps, rates
    and sequence return. Mutations tried: the evaluation placements EVAL_SEED + k -> + k + 1;
    last_success read at step -2; "success" as the mean success step share; an action repeat
    of 1; object 1's frame slice [4:7] -> [3:6]: each fails here. (The success flag read after
    the first of a step's two simulator steps is not caught: button-press' flag turns on at an
    odd simulator step on these placements.)"""
    from seqreward.envs.metaworld.run import (
        MetaWorldConfig,
        MetaWorldRun,
        demonstration,
        sequence_reward_fn,
    )

    delays = [33, 0, 40]
    config = MetaWorldConfig(task="button-press", reward="orca", eval_episodes=3, steps=1008)
    run = MetaWorldRun(config, tmp_path)
    run.setup()
    assert len(run.demo) == 18  # ORCA's medium misalignment of button-press
    row = run.evaluate(DelayedScriptedModel("button-press", delays), 7)
    hand = [_hand_scripted_episode("button-press", 10_000 + k, d) for k, d in enumerate(delays)]
    frames = np.stack([f for f, _, _ in hand])
    success = np.stack([s for _, s, _ in hand])
    env_rewards = np.stack([r for _, _, r in hand])
    assert frames.shape == (3, 63, 9)
    assert success.sum(axis=1).tolist()[::2] == [1, 0] and success[0, -1]  # as meant
    reward = sequence_reward_fn(config, demonstration(config))
    assert row == {
        "step": 7,
        "success": float(success.any(axis=1).mean()),
        "success_steps": float(success.sum(axis=1).mean()),
        "last_success": float(success[:, -1].mean()),
        "sequence_return": pytest.approx(float(reward(frames).sum(axis=1).mean()), rel=1e-6),
        "env_return": pytest.approx(float(env_rewards.sum(axis=1).mean()), rel=1e-5),
    }


@pytest.mark.slow
def test_a_cli_runs_summary_is_its_last_evaluation_and_that_a_replay_of_its_model(tmp_path, capsys):
    """Two evaluations (252, 504) with learning in between: the summary's final, best and
    last-3 scores are those of metrics.csv's rows, and the last row is what the saved
    model.zip scores when played again on the evaluation placements (with the run's fixed
    reward scale from its checkpoint). Mutations tried: model.zip saved at the first
    checkpoint (252) instead of the end; evaluate()'s predict(deterministic=False): each fails
    here. score_summary's final = values[0] passes here (both evaluations score 0 success at
    this budget; the toy env's test_train_toy_from_the_cli_writes_the_one_run_schema fails)."""
    import pickle

    from stable_baselines3 import SAC

    from seqreward.cli import main
    from seqreward.envs.metaworld.run import MetaWorldConfig, MetaWorldRun
    from seqreward.training.common import planned_updates

    out = tmp_path / "run"
    argv = ["train", "metaworld", "--task", "button-press", "--reward", "orca", "--steps", "504"]
    argv += ["--learning-starts", "126", "--eval-every", "252", "--eval-episodes", "2"]
    argv += ["--n-envs", "2", "--updates-per-step", "0.0635", "--batch-size", "32"]
    argv += ["--net-arch", "32", "32", "--algo", "sac"]  # SAC: no JAX compilation (~1 min)
    assert main([*argv, "--out", str(out), "--no-progress"]) == 0
    assert "orca on button-press (sac)" in capsys.readouterr().out
    assert (out / "policy.gif").is_file()
    rows = list(csv.DictReader((out / "metrics.csv").open()))
    assert [r["step"] for r in rows] == ["252", "504"]
    assert rows[0]["sequence_return"] != rows[1]["sequence_return"]  # the policy changed
    summary = json.loads((out / "summary.json").read_text())
    assert summary["env"] == "metaworld" and summary["steps"] == 504
    # 0.0635 x 126-step rollouts: 8 updates after each rollout ending past learning_starts
    # (252, 378, 504; SB3 trains when num_timesteps > learning_starts), counted by SB3 itself
    assert summary["updates"] == 3 * 8 == planned_updates(504, 126, 126, 8)
    for name in ("success", "success_steps", "last_success"):
        values = [float(r[name]) for r in rows]
        assert summary[f"final_{name}"] == values[-1]
        assert summary[f"best_{name}"] == max(values)
        assert summary[f"last3_{name}"] == pytest.approx(sum(values) / 2)
    record = json.loads((out / "config.json").read_text())
    config = MetaWorldConfig(**record["config"])
    replay = MetaWorldRun(config, tmp_path / "replay")
    replay.setup()
    state = pickle.loads((out / "checkpoint" / "state.pkl").read_bytes())
    replay.reward_fn.episode_scale = state["episode_scale"]
    row = replay.evaluate(SAC.load(out / "model.zip", device="cpu"), 504)
    assert {k: str(v) for k, v in row.items()} == {k: rows[-1][k] for k in row}


def test_a_learned_policy_is_a_failing_reference_only_when_it_never_succeeds(monkeypatch):
    """diagnose metaworld --policy-runs: a trained policy none of whose episodes succeeds is
    ranked with the failing references, one that succeeds on any placement is shown, not
    ranked (it does the task at its own pace). The episodes are stand-ins: the roles depend on
    the success steps alone."""
    import seqreward.envs.metaworld.demos as envs_metaworld
    import seqreward.envs.metaworld.run as training_metaworld
    from seqreward.envs.metaworld.demos import EXPERT

    monkeypatch.setattr(
        training_metaworld, "learned_policies", lambda runs, task: {"fails": 0, "succeeds": 0}
    )
    frames = np.zeros((2, 3, 9))

    def episodes(task, seeds, holds, learned, progress):
        found = {EXPERT: (frames, np.array([5.0, 4.0])), "never moves": (frames, np.zeros(2))}
        found["fails"] = (frames, np.zeros(2))
        found["succeeds"] = (frames, np.array([0.0, 1.0]))
        return found

    monkeypatch.setattr(envs_metaworld, "reference_episodes", episodes)
    setup = training_metaworld.diagnosis_setup(
        training_metaworld.MetaWorldConfig(task="button-press"), (1, 2), ["run"]
    )
    roles = {r.name: r.role for r in setup.references}
    assert roles["fails"] == "fails" and roles["succeeds"] == "neutral"
    assert roles[EXPERT] == "true" and roles["never moves"] == "fails"


@pytest.mark.parametrize(
    ("record", "ratio", "per_rollout"),
    [
        ("results/metaworld-cpu/runs/button-press/orca/crossq-seed0", 0.125, 63),
        ("results/metaworld-cpu/runs/lever-pull/orca/crossq-seed0", 0.125, 88),
    ],
)
def test_a_committed_record_reads_as_the_update_ratio_it_trained_with(record, ratio, per_rollout):
    """Records written before updates_per_step hold gradient_steps=None (one update per vector
    step of 8 envs): they read as 0.125 and the same updates per rollout, the episode length."""
    from seqreward.envs.metaworld import MetaWorldRun
    from seqreward.training.resume import resume_config

    root = Path(__file__).resolve().parents[1]
    saved = json.loads((root / record / "config.json").read_text())["config"]
    assert saved["gradient_steps"] is None and saved["n_envs"] == 8
    config = resume_config(MetaWorldRun, root / record)
    assert config.updates_per_step == ratio and config.updates_per_rollout == per_rollout


def test_env_reward_runs_train_on_metaworlds_reward_alone_and_refuse_a_pretraining_reward():
    from seqreward.envs.metaworld.run import MetaWorldConfig, MetaWorldRun
    from seqreward.errors import UsageError

    config = MetaWorldConfig(task="button-press", reward="env", n_envs=2, steps=504)
    from seqreward.training.contract import apply_env_reward

    run = MetaWorldRun(config, "unused")
    run.setup()
    venv = run.make_venv()
    apply_env_reward(config, venv)
    assert run.reward_fn is None and venv.reward_fn is None and venv.env_reward_weight == 1.0
    venv.close()
    with pytest.raises(UsageError, match="--reward env has none"):
        MetaWorldConfig(reward="env", pretrain_reward="orca", pretrain_steps=504 * 4)
    with pytest.raises(UsageError, match="did you mean 'env'"):
        MetaWorldConfig(reward="envv")


def test_every_mt1_task_is_usable_or_named_with_its_reason():
    """metaworld 3.1.1's fifty MT1 tasks: 48 with an episode length (ORCA's ten at the
    release's), two named with the placements their scripted policy fails at."""
    envs, _ = mw._import_metaworld()
    names = {name.removesuffix("-v3-goal-observable") for name in envs}
    assert len(names) == 50 and set(mw.TASKS) | set(mw.UNUSABLE) == names
    assert not set(mw.TASKS) & set(mw.UNUSABLE)
    assert {t: mw.TASKS[t] for t in mw.ORCA_TASKS} == mw.ORCA_TASKS
    assert set(mw.UNUSABLE) == {"shelf-place", "soccer"}
    from seqreward.errors import UsageError

    with pytest.raises(UsageError, match=r"soccer.*cannot be used here: its scripted policy"):
        mw.check_task("soccer")


def test_a_task_orca_picked_no_indices_for_is_misaligned_by_its_random_fast_warp():
    states, success = mw_demos.aligned_demo("coffee-button")
    medium = mw_demos.demo_indices("coffee-button", len(states), "medium", success=success)
    fast = mw_demos.demo_indices("coffee-button", len(states), "fast", 3, 0, success)
    assert medium == fast and len(medium) < len(states)


@pytest.mark.slow
def test_every_usable_tasks_scripted_policy_succeeds_within_its_episode():
    """Under the running MuJoCo with the project's patch, the demo's placement (seed 0): the
    scripted policy succeeds before its episode ends on each of the 48 tasks (about 40 s)."""
    late = {}
    for task in mw.TASKS:
        success = mw_demos.scripted_rollout(task, 0, render_size=None)["success"]
        if not success.any():
            late[task] = "never"
    assert late == {}
