"""Humanoid env, tasks, shipped demonstrations and the ordered-success metric."""

import os

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

from gymnasium.utils.env_checker import check_env

from seqreward import ordered_success
from seqreward.distance import pose_distance
from seqreward.envs.humanoid.demos import load_demo_geoms, write_demo
from seqreward.envs.humanoid.env import (
    SPAWN_HEIGHT,
    HumanoidSequenceEnv,
    demo_qpos,
    get_task,
    load_tasks,
)

TASKS = list(load_tasks())


@pytest.fixture(scope="module")
def env():
    environment = HumanoidSequenceEnv(render_mode="rgb_array", width=64, height=64)
    yield environment
    environment.close()


def test_env_passes_the_checker_and_follows_the_paper(env):
    check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=0)
    assert obs.shape == (377,) and obs[-1] == 0
    assert abs(obs[0] - SPAWN_HEIGHT) < 0.02  # observation[0] is the torso height
    assert info == {} or "geom_xpos" not in info
    for t in range(120):
        obs, reward, terminated, truncated, info = env.step(np.zeros(env.action_space.shape))
        assert terminated == (t == 119) and not truncated  # falls never end an episode early
    z = info["torso_height"]
    assert reward == pytest.approx(np.exp(-((z - 1.3) ** 2)))  # zero control: no control cost
    assert info["geom_xpos"].shape == (18, 3)
    np.testing.assert_allclose(info["geom_xpos"][1], 0.0)
    assert env.render().shape == (64, 64, 3)


def test_six_tasks_with_their_target_angles():
    assert TASKS == [
        "left-arm-up",
        "right-arm-up",
        "left-arm-out",
        "right-arm-out",
        "both-arms-out",
        "both-arms-down",
    ]
    np.testing.assert_allclose(
        get_task("left-arm-up").arm_qpos,
        np.pi * np.array([3 / 16, -3 / 16, -5 / 8, 5 / 8, -1 / 12, -5 / 8]),
    )
    with pytest.raises(ValueError, match="valid tasks are"):
        get_task("wave")


def test_user_tasks_from_a_file(tmp_path):
    path = tmp_path / "tasks.yaml"
    path.write_text("salute: [1/2, 0, -1/2, 0, 0, 0]\n")
    assert get_task("salute", path).arm_qpos[0] == pytest.approx(np.pi / 2)


def test_demo_interpolates_to_the_target(env):
    qpos = demo_qpos(env, get_task("both-arms-out"))
    assert qpos.shape == (10, env.model.nq)
    np.testing.assert_allclose(qpos[-1, 18:24], get_task("both-arms-out").arm_qpos)
    steps = np.diff(qpos[:, 18:24], axis=0)
    np.testing.assert_allclose(steps, np.broadcast_to(steps[0], steps.shape), atol=1e-12)
    np.testing.assert_allclose(qpos[:, 2], SPAWN_HEIGHT)


@pytest.mark.parametrize("task", TASKS)
def test_shipped_demos_regenerate_bit_identically(task, tmp_path):
    from seqreward.envs.humanoid.demos import load_demo_frames, stored_render

    write_demo(task, tmp_path)  # what `seqreward demo humanoid --task TASK` writes by default
    fresh = np.load(tmp_path / "geom_xpos.npy")
    assert fresh.shape == (10, 18, 3)
    np.testing.assert_array_equal(fresh, load_demo_geoms(task))
    render = stored_render(tmp_path)
    assert stored_render(task) == render
    with np.load(tmp_path / "frames.npz") as data:
        np.testing.assert_array_equal(data["frames"], load_demo_frames(task, render))


def replay(demo, hold=3):
    """Kinematic replay: each demo frame held `hold` steps, standing."""
    geoms = np.repeat(demo, hold, axis=0)
    return geoms, np.full(len(geoms), SPAWN_HEIGHT)


@pytest.mark.parametrize("task", TASKS)
def test_ordered_success_of_replays(task):
    demo = load_demo_geoms(task)
    geoms, height = replay(demo)
    assert ordered_success(geoms, demo, height) == 1.0
    assert ordered_success(geoms[::-1], demo, height) < 1.0
    assert ordered_success(geoms, demo, np.full(len(geoms), 0.3)) == 0.0  # fallen


def test_a_frame_held_two_steps_is_not_matched_but_three_are():
    # demo frames far apart (arm distance 5: similarity exp(-5) < 0.5), so a learner frame
    # matches only its own demo frame, and a match needs 3 consecutive steps
    demo = np.zeros((3, 18, 3))
    for k in range(3):
        demo[k, 12:] = 5.0 * k / np.sqrt(6 * 3)  # ||arm offset||_F = 5 k
    for hold, expected in ((1, 0.0), (2, 0.0), (3, 1.0), (4, 1.0)):
        geoms, height = replay(demo, hold=hold)
        assert ordered_success(geoms, demo, height) == expected, hold
    geoms, height = replay(demo, hold=3)
    geoms[3:6] = geoms[6:9]  # the second frame never shown: only the first is matched in order
    assert ordered_success(geoms, demo, height) == pytest.approx(1 / 3)


def test_ordered_success_by_hand():
    demo = np.zeros((2, 18, 3))
    demo[1, 12:] = 5.0
    learner = np.zeros((8, 18, 3))
    learner[4:7, 12:] = 5.0  # frame 0 for steps 0-3, frame 1 for steps 4-6
    height = np.full(8, 1.3)
    assert ordered_success(learner, demo, height) == 1.0
    assert ordered_success(learner, demo, height, run_length=4) == 0.5
    height[5] = 1.0  # a stumble breaks the run for frame 1
    assert ordered_success(learner, demo, height) == 0.5
    with pytest.raises(ValueError, match="torso_height"):
        ordered_success(learner, demo, height[:3])


def test_pose_distance_is_the_frobenius_norm_of_arm_geoms(rng):
    a = rng.normal(size=(4, 18, 3))
    b = rng.normal(size=(3, 18, 3))
    cost = pose_distance(a, b)
    assert cost.shape == (4, 3)
    assert cost[2, 1] == pytest.approx(np.linalg.norm(a[2, 12:] - b[1, 12:]))


def test_still_standing_floor_is_well_above_zero():
    from seqreward.envs.humanoid.run import still_standing_floor

    floors = {task: still_standing_floor(load_demo_geoms(task)) for task in TASKS}
    # the first demo frames are close to the initial pose: standing still already matches some
    assert all(0.3 <= f <= 0.6 for f in floors.values()), floors


def test_standing_aware_scores_of_replays_that_end_standing_or_fallen():
    from seqreward.envs.humanoid.scores import score_episode

    demo = load_demo_geoms("left-arm-out")  # (10, 18, 3)
    geoms, _ = replay(demo)  # 30 steps, every frame held 3 steps, standing
    geoms = np.concatenate([geoms, np.repeat(geoms[-1:], 10, axis=0)])  # then hold the pose
    standing = np.full(40, SPAWN_HEIGHT)
    up = score_episode(geoms, demo, standing)
    assert (up.success, up.standing_fraction, up.ends_standing) == (1.0, 1.0, True)
    assert up.standing_success == 1.0

    fallen = standing.copy()
    fallen[30:] = np.linspace(1.0, 0.2, 10)  # every frame matched, then a fall: 30 of 40 up
    down = score_episode(geoms, demo, fallen)
    assert down.success == 1.0  # the paper's metric does not see the fall
    assert down.standing_fraction == pytest.approx(30 / 40) and not down.ends_standing
    assert down.standing_success == 0.0

    stumble = standing.copy()
    stumble[32:35] = 0.9  # a stumble after the last frame is matched, then up to the end
    mid = score_episode(geoms, demo, stumble)
    assert mid.success == 1.0 and mid.ends_standing and mid.standing_success == 1.0
    assert mid.standing_fraction == pytest.approx(37 / 40)
    just_above = score_episode(geoms, demo, np.r_[standing[:-1], 1.1 + 1e-9])
    at = score_episode(geoms, demo, np.r_[standing[:-1], 1.1])  # "above" is strict
    assert just_above.ends_standing and not at.ends_standing
    with pytest.raises(ValueError, match="torso_height has no steps"):
        score_episode(np.zeros((0, 18, 3)), demo, np.zeros(0))


def test_tail_mean_and_the_run_summary_of_evaluations():
    from seqreward.evaluation.ordered import tail_mean
    from seqreward.training.schedule import score_summary

    assert tail_mean([0.2, 0.4, 1.0, 0.5]) == pytest.approx((0.4 + 1.0 + 0.5) / 3)
    assert tail_mean([0.3]) == 0.3 and np.isnan(tail_mean([]))
    rows = [
        {"success": s, "standing_success": z, "varied_success": "", "ends_standing": e}
        for s, z, e in [(0.4, 0.4, 1.0), (1.0, 0.0, 0.0), (0.7, 0.7, 1.0), (0.1, 0.0, 0.0)]
    ]
    summary = score_summary(rows, ("success", "standing_success", "varied_success"))
    assert summary["final_success"] == 0.1 and summary["final_standing_success"] == 0.0
    assert summary["best_success"] == 1.0 and summary["best_standing_success"] == 0.7
    assert summary["last3_success"] == pytest.approx(0.6)
    assert summary["last3_standing_success"] == pytest.approx(0.7 / 3)
    assert "final_varied_success" not in summary  # not evaluated: left out, not zero


def test_evaluation_schedule_adds_late_evaluations():
    from seqreward.envs.humanoid.run import HumanoidConfig

    paper = HumanoidConfig(steps=100_000, eval_every=20_000)
    assert paper.eval_steps() == [20_000, 40_000, 60_000, 80_000, 100_000]
    late = HumanoidConfig(steps=100_000, eval_every=20_000, late_evals=4)
    assert late.eval_steps() == [
        *(20_000, 40_000, 60_000, 80_000),
        *(84_000, 88_000, 92_000, 96_000, 100_000),
    ]
    short = HumanoidConfig(steps=30_000, eval_every=20_000, late_evals=1)
    assert short.eval_steps() == [20_000, 30_000]  # the late one (20k) falls on a regular one
    with pytest.raises(ValueError, match="late_evals must be >= 0"):
        HumanoidConfig(late_evals=-1)
