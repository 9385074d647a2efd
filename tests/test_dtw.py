"""soft_dtw and dtw against tslearn, brute force over all paths, and finite differences."""

import numpy as np
import pytest
from tslearn.metrics import SoftDTW, dtw_path_from_metric

from conftest import all_alignment_paths
from seqreward import dtw, soft_dtw
from seqreward.matching import time_warping

SHAPES = [(1, 1), (1, 7), (7, 1), (120, 10), (300, 50)]
GAMMAS = [1e-3, 1e-2, 0.1, 1.0, 5.0, 10.0, 1e3]


@pytest.mark.parametrize("shape", SHAPES)
@pytest.mark.parametrize("gamma", GAMMAS)
def test_soft_dtw_matches_tslearn(shape, gamma, rng):
    cost = rng.random(shape) * 3.0
    value, alignment = soft_dtw(cost, gamma)
    reference = SoftDTW(cost, gamma=gamma)
    expected_value = reference.compute()
    np.testing.assert_allclose(value, expected_value, rtol=1e-8)
    np.testing.assert_allclose(alignment, reference.grad(), rtol=1e-8, atol=1e-8)


def test_soft_dtw_equals_brute_force_over_all_paths(rng):
    cost = rng.normal(size=(4, 3))
    gamma = 0.7
    paths = np.array(list(all_alignment_paths(4, 3)))
    path_costs = (paths * cost).sum(axis=(1, 2))
    weights = np.exp(-(path_costs - path_costs.min()) / gamma)
    expected_value = path_costs.min() - gamma * np.log(weights.sum())
    expected_alignment = (weights[:, None, None] * paths).sum(axis=0) / weights.sum()
    value, alignment = soft_dtw(cost, gamma)
    np.testing.assert_allclose(value, expected_value, rtol=1e-12)
    np.testing.assert_allclose(alignment, expected_alignment, rtol=1e-12, atol=1e-14)


def test_alignment_is_the_gradient_of_the_value(rng):
    cost = rng.random((6, 4))
    gamma = 0.5
    _, alignment = soft_dtw(cost, gamma)
    step = 1e-6
    numeric = np.zeros_like(cost)
    for idx in np.ndindex(cost.shape):
        bumped = cost.copy()
        bumped[idx] += step
        dipped = cost.copy()
        dipped[idx] -= step
        numeric[idx] = (soft_dtw(bumped, gamma)[0] - soft_dtw(dipped, gamma)[0]) / (2 * step)
    np.testing.assert_allclose(alignment, numeric, atol=1e-7)


def test_small_gamma_approaches_dtw(rng):
    cost = rng.random((40, 9))
    hard_value, path = dtw(cost)
    for gamma in (1e-2, 1e-3, 1e-4):
        value, alignment = soft_dtw(cost, gamma)
        assert abs(value - hard_value) <= gamma * np.log(3) * (40 + 9)
    np.testing.assert_allclose(alignment, path, atol=1e-3)
    gamma_zero_value, gamma_zero_path = soft_dtw(cost, 0.0)
    assert gamma_zero_value == hard_value
    np.testing.assert_array_equal(gamma_zero_path, path)


@pytest.mark.parametrize("shape", [(1, 1), (1, 6), (6, 1), (30, 7), (7, 30)])
def test_dtw_matches_tslearn_path_and_value(shape, rng):
    cost = rng.random(shape)
    value, alignment = dtw(cost)
    path, expected_value = dtw_path_from_metric(cost, metric="precomputed")
    expected = np.zeros(shape)
    expected[tuple(zip(*path, strict=True))] = 1.0
    np.testing.assert_allclose(value, expected_value, rtol=1e-12)
    np.testing.assert_array_equal(alignment, expected)


def test_dtw_path_is_monotone_and_connected(rng):
    _, alignment = dtw(rng.random((25, 8)))
    cells = np.argwhere(alignment == 1)
    assert set(np.unique(alignment)) <= {0.0, 1.0}
    assert tuple(cells[0]) == (0, 0) and tuple(cells[-1]) == (24, 7)
    steps = np.diff(cells, axis=0)
    assert {tuple(s) for s in steps} <= {(1, 0), (0, 1), (1, 1)}


def test_large_costs_and_tiny_gamma_stay_finite(rng):
    cost = rng.random((60, 12)) * 1e4
    value, alignment = soft_dtw(cost, 1e-3)
    assert np.isfinite(value) and np.isfinite(alignment).all()
    np.testing.assert_allclose(value, SoftDTW(cost, gamma=1e-3).compute(), rtol=1e-8)


def test_exp_domain_and_log_domain_agree(rng):
    cost = rng.random((20, 6)) * 2.0
    gamma = 1.0
    assert (20 + 6) * (cost.max() / gamma + 1.1) < time_warping._EXP_DOMAIN_LIMIT
    fast = np.empty_like(cost)
    slow = np.empty_like(cost)
    work = [np.empty_like(cost) for _ in range(3)]
    fast_value = time_warping._soft_dtw_exp_domain(cost, gamma, fast, work[0])
    slow_value = time_warping._soft_dtw_log_domain(cost, gamma, slow, *work)
    np.testing.assert_allclose(fast_value, slow_value, rtol=1e-12)
    np.testing.assert_allclose(fast, slow, rtol=1e-10, atol=1e-14)


def test_batch_and_dtype(rng):
    cost = rng.random((5, 12, 4)).astype(np.float32)
    values, alignments = soft_dtw(cost, 1.0)
    assert values.shape == (5,) and alignments.shape == (5, 12, 4)
    assert values.dtype == np.float32 and alignments.dtype == np.float32
    for b in range(5):
        v, a = soft_dtw(cost[b].astype(np.float64), 1.0)
        np.testing.assert_allclose(values[b], v, rtol=1e-6)
        np.testing.assert_allclose(alignments[b], a, atol=1e-6)


@pytest.mark.parametrize(
    ("cost", "gamma", "message"),
    [
        (np.zeros((0, 3)), 1.0, "empty axis"),
        (np.zeros(3), 1.0, "ndim=1"),
        (np.zeros((2, 2, 2, 2)), 1.0, "ndim=4"),
        (np.array([[0.0, np.nan]]), 1.0, "non-finite"),
        (np.array([[0.0, np.inf]]), 1.0, "non-finite"),
        (np.array([["a"]]), 1.0, "real-valued"),
        (np.zeros((2, 2)), -1.0, "gamma must be"),
        (np.zeros((2, 2)), float("nan"), "gamma must be"),
    ],
)
def test_bad_input_is_rejected_with_a_clear_error(cost, gamma, message):
    with pytest.raises(ValueError, match=message):
        soft_dtw(cost, gamma)
