"""The 2D-Navigation env, its demonstrations, distance and success metric."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import seqreward.envs.nav  # noqa: F401  (registers the env)
from seqreward.envs.nav.env import (
    DEMOS,
    GridNavEnv,
    grid_distance,
    parse_demo,
    visited_in_order,
)

CLOCKWISE = [(0, 0), (0, 1), (0, 2), (0, 3), (0, 4), (1, 4), (2, 4), (2, 3)]


def test_registered_env_passes_the_gymnasium_checker():
    env = gym.make("seqreward/GridNav-v0", render_mode="rgb_array")
    check_env(env.unwrapped)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (3 * 48, 5 * 48, 3) and frame.dtype == np.uint8


def test_moves_walls_and_obstacles():
    env = GridNavEnv()
    env.reset()
    cells = [env.step(a)[4]["cell"] for a in (1, 2, 2, 1, 1, 1)]  # right into obstacle, up, up
    assert cells == [(1, 0), (0, 0), (0, 0), (0, 1), (0, 2), (0, 3)]


def test_episode_terminates_after_episode_length_with_time_in_the_observation():
    env = GridNavEnv(episode_length=3, observation="coords")
    obs, _ = env.reset()
    assert obs[2] == 0
    for t in range(3):
        obs, reward, terminated, truncated, _ = env.step(4)
        assert reward == 0 and not truncated and terminated == (t == 2)
    np.testing.assert_allclose(obs, [0.5, 0.0, 1.0])


@pytest.mark.parametrize("observation", ["onehot", "coords", "release"])
def test_every_observation_passes_the_gymnasium_checker(observation):
    check_env(GridNavEnv(observation=observation))


def test_onehot_observation_marks_the_cell_and_the_time_step():
    env = GridNavEnv(episode_length=8)
    obs, _ = env.reset()
    assert obs.shape == (15 + 9,) and obs.sum() == 2
    assert obs[1 * 5 + 0] == 1 and obs[15 + 0] == 1  # start (1, 0) at t = 0
    obs = env.step(2)[0]  # up to (0, 0)
    assert np.flatnonzero(obs).tolist() == [0 * 5 + 0, 15 + 1]
    for _ in range(7):
        obs = env.step(1)[0]  # right along the top row, then into the border
    assert np.flatnonzero(obs).tolist() == [0 * 5 + 4, 15 + 8]


def test_release_observation_is_the_cell_before_the_move_without_time():
    env = GridNavEnv(observation="release")
    obs, _ = env.reset()
    np.testing.assert_array_equal(obs, [1, 0])
    observed, frames = [], []
    for action in (2, 1, 1):  # up, right, right
        obs, _, _, _, info = env.step(action)
        observed.append(tuple(obs.astype(int)))
        frames.append(info["cell"])
    assert observed == [(1, 0), (0, 0), (0, 1)]  # one step late
    assert frames == [(0, 0), (0, 1), (0, 2)]  # the learner frames are not


def test_unknown_observation_is_refused_with_the_choices():
    with pytest.raises(ValueError, match="onehot, coords, release"):
        GridNavEnv(observation="pixels")


def test_block_revisits_is_the_release_rule():
    env = GridNavEnv(block_revisits=True)
    env.reset()
    env.step(2)  # up to (0, 0)
    assert env.step(0)[4]["cell"] == (0, 0)  # back down to the visited start is blocked


def test_shortest_path_distance_goes_around_the_wall():
    distance = grid_distance()
    assert distance.max_cost == 6
    cost = distance(np.array([[1, 0], [1, 4], [0, 3]]), np.array(DEMOS["constant-pace"]))
    np.testing.assert_array_equal(cost, [[4, 4], [2, 2], [0, 4]])


def test_ordered_success_counts_demo_cells_in_order():
    assert visited_in_order(CLOCKWISE, DEMOS["constant-pace"]) == 1.0
    assert visited_in_order(CLOCKWISE[::-1], DEMOS["constant-pace"]) == 0.5
    assert visited_in_order(CLOCKWISE, DEMOS["variable-pace"]) == 1.0
    assert visited_in_order([(2, 3)] * 8, DEMOS["constant-pace"]) == 0.0


def test_demos_by_name_cells_and_file(tmp_path):
    assert parse_demo("variable-pace") == ((0, 3), (1, 4), (2, 3))
    assert parse_demo("0,3 2,3") == ((0, 3), (2, 3))
    assert parse_demo("0,3; 1,4") == ((0, 3), (1, 4))
    path = tmp_path / "demo.json"
    path.write_text("[[0, 4], [2, 4]]")
    assert parse_demo(str(path)) == ((0, 4), (2, 4))
    with pytest.raises(ValueError, match="obstacle"):
        parse_demo("1,2")
    with pytest.raises(ValueError, match="neither a known demo"):
        parse_demo("fast")


def test_entropy_schedule_sets_ppos_weight_at_each_rollout(tmp_path, monkeypatch):
    """``ent_coef_schedule=[[0, 0.3], [0.5, 0.05]]`` over 4 rollouts: PPO trains the first two
    with 0.3 and the last two with 0.05 (fractions 0, 1/4 < 1/2; 1/2, 3/4 >= 1/2), by hand."""
    from stable_baselines3 import PPO

    from seqreward.envs.nav.run import NavConfig, NavRun

    seen = []
    original = PPO.train

    def recording_train(self):
        seen.append(self.ent_coef)
        return original(self)

    monkeypatch.setattr(PPO, "train", recording_train)
    config = NavConfig(
        steps=4 * 16, n_envs=2, eval_every=64, ent_coef_schedule=[[0, 0.3], [0.5, 0.05]]
    )
    NavRun(config, tmp_path / "run", progress=False).run()
    assert seen == [0.3, 0.3, 0.05, 0.05]


def test_dqn_stores_each_transition_with_its_own_episodes_sequence_reward(tmp_path):
    """DQN through the same wrapper: every stored reward equals the run's sequence reward of
    the episode it belongs to, recomputed from the cells decoded from the stored one-hot
    observations (each env's column holds its episodes in order, 8 steps each)."""
    import pickle

    from seqreward.envs.nav.env import N_COLS, N_ROWS
    from seqreward.envs.nav.run import NavConfig, NavRun, sequence_reward_fn

    config = NavConfig(
        algo="dqn", steps=160, n_envs=2, eval_every=160, dqn_learning_starts=32, batch_size=16
    )
    summary = NavRun(config, tmp_path / "run", progress=False).run()
    assert summary["algo"] == "dqn" and summary["steps"] == 160
    buffer = pickle.loads((tmp_path / "run" / "checkpoint" / "replay_buffer.pkl").read_bytes())
    assert buffer.full and buffer.rewards.shape == (80, 2)
    assert np.ptp(buffer.rewards) > 0.1  # episodes differ: a wrong pairing would show
    cells = np.argmax(buffer.next_observations[..., : N_ROWS * N_COLS], axis=-1)  # (80, 2)
    reward_fn = sequence_reward_fn(config)
    for env in range(2):
        episodes = [divmod(int(i), N_COLS) for i in cells[:, env]]
        episodes = np.array(episodes).reshape(10, 8, 2)  # 10 episodes of 8 cells (row, col)
        expected = reward_fn(episodes)  # (10, 8)
        np.testing.assert_allclose(buffer.rewards[:, env].reshape(10, 8), expected, rtol=1e-6)


class ScriptedPolicy:
    """A stand-in for an SB3 model: ``predict`` plays a fixed list of actions."""

    def __init__(self, actions: list[int]) -> None:
        self.actions = iter(actions)

    def predict(self, obs, deterministic: bool = True):
        return np.int64(next(self.actions)), None


@pytest.mark.parametrize(
    ("actions", "path", "expected"),
    [  # down 0, right 1, up 2, left 3; from (1, 0) around the wall in row 1
        ([2, 1, 1, 1, 1, 0, 0, 3], CLOCKWISE, 1.0),  # (0,3), (1,4), (2,3): in the demo's order
        (  # the same three cells, last to first: only (0, 3) counts, at the end
            [0, 1, 1, 1, 1, 2, 2, 3],
            [(2, 0), (2, 1), (2, 2), (2, 3), (2, 4), (1, 4), (0, 4), (0, 3)],
            1 / 3,
        ),
    ],
)
def test_a_nav_evaluation_scores_the_policys_path_in_order(tmp_path, actions, path, expected):
    pytest.importorskip("stable_baselines3")
    from seqreward.envs.nav.run import NavConfig, NavRun

    run = NavRun(NavConfig(demo="variable-pace", steps=64), tmp_path, progress=False)
    run.setup()
    row = run.evaluate(ScriptedPolicy(actions), step=64)
    assert row["cells"] == " ".join(f"{r},{c}" for r, c in path)
    assert row["success"] == pytest.approx(expected)
    assert row["success"] == visited_in_order(path, DEMOS["variable-pace"])
    assert row["sequence_return"] == pytest.approx(float(run.reward_fn(np.array([path]))[0].sum()))


def test_shortest_path_goes_around_a_wall_and_breaks_ties_by_move_order():
    """Hand-computed: a wall across the middle row but its right end; on an open 2x2 grid the
    path takes the first move tried."""
    from seqreward.distance.grid import shortest_path

    walled = np.array([[1, 1, 1], [0, 0, 1], [1, 1, 1]], dtype=bool)
    assert shortest_path(walled, (0, 0), (2, 0)) == [(0, 1), (0, 2), (1, 2), (2, 2), (2, 1), (2, 0)]
    assert shortest_path(walled, (0, 0), (0, 0)) == []
    open_grid = np.ones((2, 2), dtype=bool)
    assert shortest_path(open_grid, (0, 0), (1, 1), ((1, 0), (0, 1))) == [(1, 0), (1, 1)]
    assert shortest_path(open_grid, (0, 0), (1, 1), ((0, 1), (1, 0))) == [(0, 1), (1, 1)]
    with pytest.raises(ValueError, match="cannot be reached"):
        shortest_path(np.array([[1, 0, 1]], dtype=bool), (0, 0), (0, 2))
