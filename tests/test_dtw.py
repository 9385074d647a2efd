"""soft_dtw and dtw against tslearn, brute force over all paths, and finite differences."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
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


def log_domain(cost, gamma):
    """The log-domain pass alone: (value, alignment)."""
    alignment = np.empty(cost.shape)
    work = [np.empty(cost.shape) for _ in range(3)]
    return time_warping._soft_dtw_log_domain(cost, gamma, alignment, *work), alignment


def exp_domain(cost, gamma):
    """The exp-domain pass alone: (ok, value, alignment); ok is False when it declined."""
    n_rows, n_cols = cost.shape
    n_seg = time_warping._n_segments(np.abs(cost).max() / gamma, n_cols)
    alignment = np.empty(cost.shape)
    work, scales, two_k = np.empty(cost.shape), np.empty((4, n_rows, n_seg)), np.empty(n_cols)
    ok, value = time_warping._soft_dtw_exp_domain(cost, gamma, alignment, work, scales, two_k)
    return ok, value, alignment


def rounding_tolerance(cost, gamma):
    """Absolute error of an alignment computed in float64, from the rounding of R / gamma.

    The alignment is a function of differences of R / gamma, R <= (T + M) max|C|, each known to
    about eps (T + M) max|C| / gamma; a margin of 100 covers tslearn's own accumulation.
    """
    return 1e-8 + 100 * np.finfo(float).eps * sum(cost.shape) * np.abs(cost).max() / gamma


LONG_SHAPES = [(1000, 100), (100, 1000), (300, 300), (1000, 2), (1, 1000), (1000, 1)]


@pytest.mark.parametrize("shape", LONG_SHAPES)
@pytest.mark.parametrize("gamma", [1e-3, 5.0, 1e3, 1e6])
@pytest.mark.parametrize("scale", [1.0, 1e4])
def test_long_episodes_match_tslearn_and_the_log_domain(shape, gamma, scale, rng):
    cost = rng.random(shape) * scale
    value, alignment = soft_dtw(cost, gamma)
    reference = SoftDTW(cost, gamma=gamma)
    expected_value = reference.compute()
    np.testing.assert_allclose(value, expected_value, rtol=1e-8)
    atol = rounding_tolerance(cost, gamma)
    np.testing.assert_allclose(alignment, reference.grad(), rtol=1e-8, atol=atol)
    slow_value, slow_alignment = log_domain(cost, gamma)
    np.testing.assert_allclose(value, slow_value, rtol=1e-8)
    np.testing.assert_allclose(alignment, slow_alignment, rtol=1e-8, atol=atol)


@pytest.mark.parametrize("shape", [(1, 1000), (1000, 1)])
@pytest.mark.parametrize("gamma", [1e-3, 5.0, 1e6])
def test_a_single_row_or_column_has_one_path(shape, gamma, rng):
    cost = rng.random(shape) * 1e4
    value, alignment = soft_dtw(cost, gamma)
    np.testing.assert_allclose(value, cost.sum(), rtol=1e-12)
    np.testing.assert_allclose(alignment, 1.0, rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("shape", "gamma", "scale"),
    [
        ((120, 10), 5.0, 1.0),
        ((300, 300), 5.0, 1.0),
        ((1000, 100), 5.0, 1.0),
        ((1000, 1000), 5.0, 1.0),
        ((1000, 1000), 1.0, 1.0),
        ((500, 500), 1e3, 1e4),
        ((200, 300), 1.0, -1.0),
        ((40, 700), 0.5, 1.0),
    ],
)
def test_exp_domain_covers_long_episodes_and_agrees_with_the_log_domain(shape, gamma, scale, rng):
    # scale -1: standard normal costs, negative ones included
    cost = rng.random(shape) * scale if scale > 0 else rng.normal(size=shape)
    ok, fast_value, fast = exp_domain(cost, gamma)
    assert ok, "the exp-domain pass declined an episode it is meant to cover"
    slow_value, slow = log_domain(cost, gamma)
    np.testing.assert_allclose(fast_value, slow_value, rtol=1e-12)
    np.testing.assert_allclose(fast, slow, rtol=1e-8, atol=1e-12)


def test_exp_domain_declines_what_it_cannot_hold_and_the_log_domain_answers(rng):
    cost = rng.random((1000, 100)) * 100.0  # costs 20x gamma: W spans > e^600 inside a segment
    ok, _, _ = exp_domain(cost, 5.0)
    assert not ok
    value, alignment = soft_dtw(cost, 5.0)
    slow_value, slow = log_domain(cost, 5.0)
    assert value == slow_value
    np.testing.assert_array_equal(alignment, slow)


cases = st.builds(
    lambda n_rows, n_cols, seed, kind, magnitude, gamma: (
        adversarial_cost(n_rows, n_cols, seed, kind, magnitude),
        gamma,
    ),
    st.integers(1, 400),
    st.integers(1, 300),
    st.integers(0, 2**32 - 1),
    st.sampled_from(["uniform", "spikes", "cheap-column", "walls", "negative", "constant"]),
    st.sampled_from([1e-3, 1.0, 30.0, 1e3, 1e4]),
    st.sampled_from([1e-3, 0.1, 1.0, 5.0, 100.0, 1e4]),
)


def adversarial_cost(n_rows, n_cols, seed, kind, magnitude):
    """Cost matrices that stress the exp domain's range: spikes, walls, one cheap column, ..."""
    gen = np.random.default_rng(seed)
    cost = gen.random((n_rows, n_cols))
    if kind == "spikes":
        cost = np.where(gen.random(cost.shape) < 0.05, 1.0, 1e-3 * cost)
    elif kind == "cheap-column":
        cost[:, gen.integers(n_cols)] = 0.0
    elif kind == "walls":  # expensive rows and columns the paths must cross
        cost[gen.random(n_rows) < 0.1] = 1.0
        cost[:, gen.random(n_cols) < 0.1] = 1.0
    elif kind == "negative":
        cost = 2.0 * cost - 1.0
    elif kind == "constant":
        cost[:] = 1.0
    return cost * magnitude


@settings(max_examples=40, deadline=None)
@given(cases)
def test_long_adversarial_episodes_stay_finite_and_exact(case):
    cost, gamma = case
    value, alignment = soft_dtw(cost, gamma)
    assert np.isfinite(value) and np.isfinite(alignment).all()
    assert (alignment >= 0).all() and (alignment <= 1 + 1e-9).all()
    assert np.isclose(alignment[0, 0], 1) and np.isclose(alignment[-1, -1], 1)
    assert (alignment.sum(axis=1) >= 1 - 1e-6).all() and (alignment.sum(axis=0) >= 1 - 1e-6).all()
    slow_value, slow = log_domain(cost, gamma)
    np.testing.assert_allclose(value, slow_value, rtol=1e-8, atol=1e-8 * gamma)
    np.testing.assert_allclose(alignment, slow, rtol=1e-8, atol=rounding_tolerance(cost, gamma))


def test_long_batches_equal_single_episodes_in_both_dtypes(rng):
    cost = rng.random((4, 300, 200))  # big enough for the threaded path
    values, alignments = soft_dtw(cost, 5.0)
    values32, alignments32 = soft_dtw(cost.astype(np.float32), 5.0)
    assert values32.dtype == np.float32 and alignments32.dtype == np.float32
    for b in range(4):
        value, alignment = soft_dtw(cost[b], 5.0)
        assert values[b] == value
        np.testing.assert_array_equal(alignments[b], alignment)
        np.testing.assert_allclose(values32[b], value, rtol=1e-5)
        np.testing.assert_allclose(alignments32[b], alignment, atol=1e-5)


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
