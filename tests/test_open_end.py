"""Open-end (soft-)DTW against a brute force over every alignment path on tiny inputs."""

import itertools

import numpy as np
import pytest
from scipy.special import logsumexp

from seqreward import sequence_reward
from seqreward.matching import open_end_soft_dtw, soft_dtw


def open_end_paths(n_rows, n_cols):
    """Every monotone path (steps (1,1), (1,0), (0,1)) from (0, 0) to (n_rows-1, any j)."""
    paths = []

    def extend(path):
        i, j = path[-1]
        if i == n_rows - 1:
            paths.append(list(path))
        for di, dj in ((1, 1), (1, 0), (0, 1)):
            if i + di < n_rows and j + dj < n_cols:
                extend([*path, (i + di, j + dj)])

    extend([(0, 0)])
    return paths


def brute_force(cost, gamma):
    paths = open_end_paths(*cost.shape)
    costs = np.array([sum(cost[c] for c in p) for p in paths])
    if gamma == 0:
        return costs.min(), None
    weights = np.exp(-(costs - costs.min()) / gamma)
    weights /= weights.sum()
    alignment = np.zeros(cost.shape)
    for w, p in zip(weights, paths, strict=True):
        for c in p:
            alignment[c] += w
    return -gamma * logsumexp(-costs / gamma), alignment


@pytest.mark.parametrize("shape", [(1, 3), (3, 1), (3, 3), (4, 3), (3, 5), (5, 2)])
@pytest.mark.parametrize("gamma", [0.3, 1.0, 5.0])
def test_soft_open_end_equals_brute_force(shape, gamma):
    cost = np.random.default_rng(sum(shape)).random(shape) * 3
    value, alignment = open_end_soft_dtw(cost, gamma)
    expected_value, expected_alignment = brute_force(cost, gamma)
    assert value == pytest.approx(expected_value, abs=1e-10)
    np.testing.assert_allclose(alignment, expected_alignment, atol=1e-10)


@pytest.mark.parametrize("shape", [(1, 3), (3, 3), (4, 3), (3, 5), (5, 2)])
def test_hard_open_end_is_an_optimal_prefix_path(shape):
    cost = np.random.default_rng(7 + sum(shape)).random(shape)
    value, path = open_end_soft_dtw(cost, 0.0)
    assert value == pytest.approx(brute_force(cost, 0.0)[0])
    assert set(np.unique(path)) <= {0.0, 1.0}
    cells = sorted(zip(*np.nonzero(path), strict=True))
    assert cells[0] == (0, 0) and cells[-1][0] == shape[0] - 1
    for (i, j), (k, m) in itertools.pairwise(cells):
        assert (k - i, m - j) in ((1, 1), (1, 0), (0, 1))
    assert sum(cost[c] for c in cells) == pytest.approx(value)


def test_a_single_demo_frame_or_an_expensive_tail_reduces_to_dtw():
    rng = np.random.default_rng(0)
    cost = rng.random((6, 1))
    for gamma in (0.0, 1.0):
        np.testing.assert_allclose(open_end_soft_dtw(cost, gamma)[1], soft_dtw(cost, gamma)[1])
    # a demo the episode matched fully: the full-path end dominates, as in standard DTW
    cost = np.abs(np.arange(6.0)[:, None] - np.arange(6.0)[None, :])
    np.testing.assert_allclose(open_end_soft_dtw(cost, 0.0)[1], soft_dtw(cost, 0.0)[1])


def test_batch_float32_and_validation():
    cost = np.random.default_rng(1).random((3, 4, 5)).astype(np.float32)
    values, alignments = open_end_soft_dtw(cost, 1.0)
    assert values.shape == (3,) and alignments.dtype == np.float32
    np.testing.assert_allclose(alignments[1], open_end_soft_dtw(cost[1], 1.0)[1], rtol=1e-6)
    with pytest.raises(ValueError, match="gamma"):
        open_end_soft_dtw(cost, -1.0)


@pytest.mark.parametrize("method", ["dtw", "sdtw", "dtw+", "sdtw+"])
def test_open_end_rewards_do_not_charge_the_unreached_demo(method):
    """An episode cut halfway through following the demo: open-end matches it with the
    demonstration's first half (reward 1 per step on exact matches); the complete alignment
    must also cover the demo frames it never reached."""
    demo = np.arange(8.0)
    learner = np.arange(4.0)
    cost = np.abs(learner[:, None] - demo[None, :])
    opts = {"transform": "linear", "max_cost": 8.0}
    if method.startswith("sdtw"):
        opts["gamma"] = 0.01
    open_end = sequence_reward(cost, method, open_end=True, **opts)
    complete = sequence_reward(cost, method, **opts)
    assert open_end.sum() > complete.sum()
    if method in ("dtw", "sdtw"):
        np.testing.assert_allclose(open_end, 1.0, atol=1e-6)
        assert complete[-1] < 1.0  # the last step is charged for demo frames 3..7
