"""Hypothesis property tests over random cost matrices."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from seqreward import METHODS, dtw, sequence_reward, soft_dtw

costs = st.tuples(st.integers(1, 12), st.integers(1, 6)).flatmap(
    lambda shape: arrays(np.float64, shape, elements=st.floats(0, 50, allow_subnormal=False))
)
batches = st.tuples(st.integers(1, 4), st.integers(1, 10), st.integers(1, 5)).flatmap(
    lambda shape: arrays(np.float64, shape, elements=st.floats(0, 5, allow_subnormal=False))
)
gammas = st.sampled_from([0.0, 1e-3, 0.1, 1.0, 5.0, 100.0])


@settings(max_examples=150, deadline=None)
@given(costs, gammas)
def test_soft_alignment_is_a_probability_of_visiting_each_cell(cost, gamma):
    value, alignment = soft_dtw(cost, gamma)
    assert np.isfinite(value)
    assert (alignment >= -1e-12).all() and (alignment <= 1 + 1e-9).all()
    assert np.isclose(alignment[0, 0], 1) and np.isclose(alignment[-1, -1], 1)
    # every path visits every row and every column at least once
    assert (alignment.sum(axis=1) >= 1 - 1e-9).all()
    assert (alignment.sum(axis=0) >= 1 - 1e-9).all()
    # the value is a soft minimum: never above the hard DTW value
    assert value <= dtw(cost)[0] + 1e-9 * (1 + abs(value))


@settings(max_examples=150, deadline=None)
@given(costs)
def test_dtw_path_is_monotone(cost):
    _, alignment = dtw(cost)
    cells = np.argwhere(alignment > 0)  # row-major order follows the path
    steps = np.diff(cells, axis=0)
    assert {tuple(s) for s in steps} <= {(1, 0), (0, 1), (1, 1)}
    assert len(cells) >= max(cost.shape)


@settings(max_examples=60, deadline=None)
@given(batches, st.sampled_from(sorted(METHODS)))
def test_rewards_are_finite_and_batches_equal_single_episodes(cost, method):
    rewards = sequence_reward(cost, method)
    assert rewards.shape == cost.shape[:2] and np.isfinite(rewards).all()
    # TemporalOT's release rewards the negative plan-weighted cost; the others are non-negative
    assert (rewards <= 0).all() if method == "temporal-ot" else (rewards >= 0).all()
    for b in range(cost.shape[0]):
        np.testing.assert_allclose(rewards[b], sequence_reward(cost[b], method), rtol=1e-9)


@settings(max_examples=60, deadline=None)
@given(batches)
def test_orca_reward_never_decreases(cost):
    rewards = sequence_reward(cost, "orca", monotone=True)
    assert (np.diff(rewards, axis=1) >= 0).all() and (rewards <= 1).all()
    # the release's reward (no running max in the last column) is bounded by it, and its
    # running maximum is the monotone reward
    release = sequence_reward(cost, "orca")
    np.testing.assert_allclose(np.maximum.accumulate(release, axis=1), rewards, rtol=1e-12)


@settings(max_examples=60, deadline=None)
@given(batches, st.sampled_from(["dtw+", "sdtw+"]))
def test_plus_reward_never_below_the_plain_reward(cost, method):
    plus = sequence_reward(cost, method)
    plain = sequence_reward(cost, method.rstrip("+"))
    assert (plus >= plain - 1e-12).all()


@settings(max_examples=60, deadline=None)
@given(batches, st.permutations(range(5)))
def test_nearest_reward_ignores_order(cost, order):
    """Nearest-frame matching has no alignment: shuffling the demo frames changes no reward,
    and reversing the learner's steps reverses its rewards (the paper's Prop. 2, exactly)."""
    rewards = sequence_reward(cost, "nearest")
    columns = [j for j in order if j < cost.shape[2]]
    np.testing.assert_array_equal(sequence_reward(cost[:, :, columns], "nearest"), rewards)
    np.testing.assert_array_equal(sequence_reward(cost[:, ::-1], "nearest"), rewards[:, ::-1])
