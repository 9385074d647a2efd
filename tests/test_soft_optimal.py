"""The entropy-regularised optimum over the 2D-Navigation action tree (``seqreward audit nav``)."""

import itertools
from dataclasses import replace

import numpy as np
import pytest

from seqreward.envs.nav.audit import (
    action_sequences,
    all_paths,
    audit,
    soft_backup,
    soft_optimal_audit,
)
from seqreward.envs.nav.env import ACTIONS, DEMOS, GridNavEnv
from seqreward.envs.nav.run import NavConfig, sequence_reward_fn

CLOCKWISE = "0,0 0,1 0,2 0,3 0,4 1,4 2,4 2,3"


def rewards_for(demo: str):
    base = NavConfig(demo=demo)
    return lambda method: sequence_reward_fn(replace(base, reward=method))


def test_action_sequences_replay_the_env_step_by_step():
    sequences = action_sequences(4, block_revisits=True)
    assert sequences.shape == (5**4, 4, 2)
    for code, actions in enumerate(itertools.product(range(len(ACTIONS)), repeat=4)):
        if code % 37:  # a spread-out sample of the 625 sequences
            continue
        env = GridNavEnv(episode_length=4, block_revisits=True)
        env.reset()
        cells = [env.step(a)[4]["cell"] for a in actions]
        assert [tuple(c) for c in sequences[code]] == cells


def test_action_sequences_cover_exactly_the_distinct_paths():
    distinct = np.unique(action_sequences(5).reshape(5**5, -1), axis=0)
    np.testing.assert_array_equal(distinct, all_paths(5).reshape(len(distinct), -1))


def brute_force_soft_value(leaf, alpha):
    """Soft value of the root by explicit recursion over prefixes (independent of the backup)."""
    depth = leaf.ndim

    def value(prefix):
        if len(prefix) == depth:
            return leaf[prefix]
        q = np.array([value((*prefix, a)) for a in range(leaf.shape[0])])
        return alpha * np.log(np.sum(np.exp(q / alpha)))

    return value(())


def test_soft_backup_equals_a_brute_force_recursion_on_a_small_tree():
    rng = np.random.default_rng(0)
    leaf = rng.normal(size=(3, 3, 3, 3))
    for alpha in (2.0, 0.3, 0.05):
        values = soft_backup(leaf, alpha)
        np.testing.assert_allclose(values[0], brute_force_soft_value(leaf, alpha), rtol=1e-10)
        assert [v.shape for v in values] == [(3,) * d for d in range(5)]


def test_soft_value_is_the_entropy_regularised_objective_of_its_policy():
    """V(root) = E_pi[G] + alpha * sum_h P(reach h) H(pi(.|h)), for pi = softmax(Q / alpha)."""
    rng = np.random.default_rng(1)
    leaf, alpha = rng.normal(size=(4, 4, 4)), 0.4
    values = soft_backup(leaf, alpha)

    def policy(prefix):
        q = values[len(prefix) + 1][prefix]
        return np.exp(q / alpha) / np.exp(q / alpha).sum()

    expected, entropy = 0.0, 0.0
    for depth in range(4):
        for prefix in itertools.product(range(4), repeat=depth):
            reach = np.prod([policy(prefix[:d])[prefix[d]] for d in range(depth)])
            if depth == 3:
                expected += reach * leaf[prefix]
            else:
                pi = policy(prefix)
                entropy += reach * -(pi * np.log(pi)).sum()
    assert values[0] == pytest.approx(expected + alpha * entropy, rel=1e-10)


def test_as_alpha_goes_to_zero_the_soft_optimum_is_the_hard_return_maximiser():
    for demo in DEMOS:
        _, hard = audit(rewards_for(demo), DEMOS[demo], ["sdtw+", "orca"])
        soft = soft_optimal_audit(rewards_for(demo), DEMOS[demo], ["sdtw+", "orca"], (0.0, 1e-4))
        for row in hard:
            for alpha in (0.0, 1e-4):
                s = next(r for r in soft if r.method == row.method and r.alpha == alpha)
                assert s.soft_value == pytest.approx(row.best_return, rel=1e-3)
                assert s.greedy_success == row.best_success_max


def test_sdtw_plus_soft_optimum_needs_a_small_temperature_on_constant_pace():
    rows = soft_optimal_audit(
        rewards_for("constant-pace"), DEMOS["constant-pace"], ["sdtw+"], (0.25, 0.01)
    )
    high, low = rows
    up = ACTIONS.index((-1, 0))
    assert high.greedy_success == 0.0 and high.first_move[up] < 0.2
    assert low.greedy_path == CLOCKWISE and low.greedy_success == 1.0
    assert low.first_move[up] > 0.99 and low.expected_success > 0.99
    assert sum(high.first_move) == pytest.approx(1.0)
