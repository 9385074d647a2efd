"""ot_plan against POT, marginals, and TemporalOT's band."""

import numpy as np
import ot
import pytest

from seqreward import ot_plan
from seqreward.matching import diagonal_band


def uniform(n):
    return np.full(n, 1.0 / n)


@pytest.mark.parametrize("shape", [(1, 1), (1, 5), (5, 1), (8, 2), (120, 10), (40, 40)])
def test_exact_plan_equals_pot_emd(shape, rng):
    cost = rng.random(shape)
    plan = ot_plan(cost)
    expected = ot.emd(uniform(shape[0]), uniform(shape[1]), cost)
    np.testing.assert_allclose(plan, expected, atol=1e-12)


@pytest.mark.parametrize("reg", [0.05, 0.3, 1.0])
def test_sinkhorn_plan_equals_pot_log_sinkhorn(reg, rng):
    cost = rng.random((30, 7))
    plan = ot_plan(cost, reg=reg, tol=1e-12, max_iter=20000)
    expected = ot.sinkhorn(
        uniform(30), uniform(7), cost, reg, method="sinkhorn_log", stopThr=1e-13, numItermax=50000
    )
    np.testing.assert_allclose(plan, expected, atol=1e-9)


@pytest.mark.parametrize("reg", [0.0, 0.01, 0.5])
def test_plans_have_uniform_marginals(reg, rng):
    cost = rng.random((4, 17, 6))
    plans = ot_plan(cost, reg=reg)
    assert plans.shape == cost.shape and (plans >= 0).all()
    np.testing.assert_allclose(plans.sum(axis=2), 1 / 17, atol=1e-7)
    np.testing.assert_allclose(plans.sum(axis=1), 1 / 6, atol=1e-7)


def test_small_regularisation_approaches_the_exact_plan(rng):
    cost = rng.random((12, 5))
    exact = ot_plan(cost)
    entropic = ot_plan(cost, reg=1e-3, max_iter=20000)
    assert abs((cost * exact).sum() - (cost * entropic).sum()) < 1e-3


def test_band_keeps_the_monotone_plan_feasible():
    for n_learner, n_demo in [(120, 10), (10, 120), (8, 2), (5, 5), (7, 3)]:
        mask = diagonal_band(n_learner, n_demo, 0)
        # The north-west corner plan for uniform marginals puts mass where the time intervals
        # [t/T, (t+1)/T) and [j/M, (j+1)/M) overlap; the band of width 0 is exactly that support.
        t = np.arange(n_learner)[:, None]
        j = np.arange(n_demo)[None, :]
        overlap = np.minimum((t + 1) / n_learner, (j + 1) / n_demo) - np.maximum(
            t / n_learner, j / n_demo
        )
        np.testing.assert_array_equal(mask, overlap > 1e-12)
        plan = ot_plan(np.zeros((n_learner, n_demo)), reg=0.01, mask=mask)
        np.testing.assert_allclose(plan.sum(axis=1), 1 / n_learner, atol=1e-8)
        assert (plan[~mask] == 0).all()


def test_band_width_counts_frames_of_the_longer_sequence():
    mask = diagonal_band(20, 20, 3)
    t, j = np.indices((20, 20))
    np.testing.assert_array_equal(mask, np.abs(t - j) <= 3)


def test_bad_mask_and_options_are_rejected(rng):
    cost = rng.random((4, 3))
    with pytest.raises(ValueError, match="reg > 0"):
        ot_plan(cost, mask=np.ones((4, 3), bool))
    with pytest.raises(ValueError, match="shape"):
        ot_plan(cost, reg=0.1, mask=np.ones((3, 3), bool))
    with pytest.raises(ValueError, match="no allowed cell"):
        ot_plan(cost, reg=0.1, mask=np.eye(4, 3, dtype=bool) & False)
    with pytest.raises(ValueError, match="reg must be"):
        ot_plan(cost, reg=-1)
