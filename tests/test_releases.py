"""ORCA and TemporalOT against their authors' releases, written out here with plain loops.

The formulas follow REFERENCE-FACTS ("ORCA and TemporalOT releases"); none of them calls
seqreward. Our defaults must give the same per-step rewards within 1e-6 on random costs of
several shapes, T < M, T = M and T > M. For T < M, where the release's TemporalOT mask is broken,
the mask below is the one we document (the ORCA authors' row split), pinned by hand in test_ot.
"""

import numpy as np
import pytest
from scipy.special import logsumexp

from seqreward import sequence_reward
from seqreward.distance import cosine_distance

SHAPES = [(4, 9), (10, 25), (8, 60), (9, 9), (50, 50), (30, 7), (88, 60), (120, 10)]


# --- the releases, written out --------------------------------------------------------------


def release_orca(cost, tau=1.0):
    """Coverage with the running max in every column but the last; reward = last column."""
    n_rows, n_cols = cost.shape
    prob = np.exp(-cost / tau)
    covered = np.zeros((n_rows, n_cols))
    for t in range(n_rows):
        for j in range(n_cols - 1):
            before = covered[t, j - 1] if j > 0 else 1.0
            earlier = covered[t - 1, j] if t > 0 else 0.0
            covered[t, j] = max(earlier, before * prob[t, j])
        covered[t, n_cols - 1] = covered[t, n_cols - 2] * prob[t, n_cols - 1]
    return covered[:, -1]


def release_mask(n_rows, n_cols, k):
    """Band of k demo frames around an even split; T < M: the split over demo frames instead."""
    diagonal = np.zeros((n_rows, n_cols), dtype=bool)
    if n_rows >= n_cols:
        per_col = [
            n_rows // n_cols + (1 if n_cols - c - 1 < n_rows % n_cols else 0) for c in range(n_cols)
        ]
        row = 0
        for c in range(n_cols):
            for _ in range(per_col[c]):
                diagonal[row, c] = True
                row += 1
    else:
        per_row = [
            n_cols // n_rows + (1 if n_rows - r - 1 < n_cols % n_rows else 0) for r in range(n_rows)
        ]
        col = 0
        for r in range(n_rows):
            for _ in range(per_row[r]):
                diagonal[r, col] = True
                col += 1
    mask = np.zeros((n_rows, n_cols), dtype=bool)
    for r in range(n_rows):
        for c in range(n_cols):
            if diagonal[r, c]:
                for cc in range(max(0, c - k), min(n_cols, c + k + 1)):
                    mask[r, cc] = True
    return mask


def release_sinkhorn(cost, mask, reg=0.01, n_iter=100, stop=1e-9):
    """Log-domain Sinkhorn: column update, then row update; marginals checked every 10."""
    n_rows, n_cols = cost.shape
    a = np.ones(n_rows) / n_rows
    b = np.ones(n_cols) / n_cols
    m = mask.astype(float)
    scaled = -cost / reg * m + (-1e6) * (1 - m)
    u = np.zeros(n_rows)
    v = np.zeros(n_cols)
    for i in range(n_iter):
        v = np.log(b) - logsumexp(scaled + u[:, None], axis=0)
        u = np.log(a) - logsumexp(scaled + v[None, :], axis=1)
        if i % 10 == 0:
            plan = np.exp(scaled + u[:, None] + v[None, :])
            if np.linalg.norm(plan.sum(axis=0) - b) < stop:
                return plan
    return np.exp(scaled + u[:, None] + v[None, :])


def release_temporal_ot(cost, k=10, reg=0.01, n_iter=100):
    plan = release_sinkhorn(cost, release_mask(*cost.shape, k), reg, n_iter)
    return -(plan * cost).sum(axis=1)


def release_context_cosine(x, y, n_context=3):
    """Cosine distance averaged over n_context forward-shifted frames of both sequences."""
    total = np.zeros((len(x), len(y)))
    for i in range(n_context):
        xs = x[np.minimum(np.arange(len(x)) + i, len(x) - 1)]
        ys = y[np.minimum(np.arange(len(y)) + i, len(y) - 1)]
        for t in range(len(x)):
            for j in range(len(y)):
                total[t, j] += 1 - xs[t] @ ys[j] / (np.linalg.norm(xs[t]) * np.linalg.norm(ys[j]))
    return total / n_context


# --- comparisons ------------------------------------------------------------------------------


@pytest.mark.parametrize("shape", [*SHAPES, (1, 5), (6, 2)])
def test_orca_default_is_the_release(shape, rng):
    for scale in (1.0, 0.1):  # similarities spread over (0.37, 1] and near 1
        cost = scale * rng.random(shape)
        np.testing.assert_allclose(sequence_reward(cost, "orca"), release_orca(cost), atol=1e-6)


def test_orca_release_falls_when_the_learner_leaves_the_last_frame():
    demo = np.arange(4.0)
    learner = np.array([0, 1, 2, 3, 3, 1, 0], dtype=float)
    cost = np.abs(learner[:, None] - demo[None, :])
    release = sequence_reward(cost, "orca")
    np.testing.assert_allclose(release, release_orca(cost), atol=1e-12)
    assert release[4] == pytest.approx(1.0) and release[-1] < 0.1
    monotone = sequence_reward(cost, "orca", monotone=True)
    np.testing.assert_allclose(monotone, np.maximum.accumulate(release), atol=1e-12)


@pytest.mark.parametrize("shape", SHAPES)
def test_temporal_ot_default_is_the_release_on_random_costs(shape, rng):
    cost = rng.random(shape)
    ours = sequence_reward(cost, "temporal-ot", context=1)
    np.testing.assert_allclose(ours, release_temporal_ot(cost), atol=1e-6)
    # the release's rows carry 1/T of mass: rewards are -(cost under the row's plan) / T
    assert (ours <= 0).all() and (ours >= -cost.max(axis=1) / shape[0] - 1e-12).all()


@pytest.mark.parametrize("shape", SHAPES)
def test_temporal_ot_default_is_the_release_on_context_cosine_costs(shape, rng):
    x = rng.normal(size=(shape[0], 16))
    y = rng.normal(size=(shape[1], 16))
    ours = sequence_reward(cosine_distance(x, y), "temporal-ot")  # context 3 by default
    np.testing.assert_allclose(ours, release_temporal_ot(release_context_cosine(x, y)), atol=1e-6)


@pytest.mark.parametrize(("width", "n_iter"), [(0, 100), (2, 100), (10, 30), (3, 7)])
def test_temporal_ot_width_and_iterations_follow_the_release(width, n_iter, rng):
    for shape in [(88, 60), (120, 10), (12, 40)]:
        cost = rng.random(shape)
        ours = sequence_reward(cost, "temporal-ot", context=1, width=width, max_iter=n_iter)
        expected = release_temporal_ot(cost, k=width, n_iter=n_iter)
        np.testing.assert_allclose(ours, expected, atol=1e-6)


def test_the_release_mask_is_all_ones_at_t120_m10_k10():
    assert release_mask(120, 10, 10).all()  # the fact REFERENCE-FACTS states, checked here


def test_context_cost_is_usable_by_every_method(rng):
    x = rng.normal(size=(14, 5))
    y = rng.normal(size=(6, 5))
    expected = release_context_cosine(x, y, 4)
    for method in ("dtw", "sdtw+", "ot", "orca"):
        ours = sequence_reward(cosine_distance(x, y), method, context=4)
        np.testing.assert_allclose(ours, sequence_reward(expected, method), atol=1e-9)
