"""ot_plan against POT, marginals, convergence warnings, and TemporalOT's masks."""

import warnings

import numpy as np
import ot
import pytest

from seqreward import ot_plan
from seqreward.matching import diagonal_band, temporal_ot_mask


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


def test_sinkhorn_warns_when_it_stops_before_converging(rng):
    cost = rng.random((30, 7))
    with pytest.warns(UserWarning, match=r"max_iter=3 iterations.*tol=1e-09.*Raise max_iter"):
        ot_plan(cost, reg=0.01, max_iter=3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ot_plan(cost, reg=0.01, max_iter=3, warn=False)  # a deliberate fixed budget
        plan = ot_plan(cost, reg=0.5)  # converges well within the default budget
    assert np.linalg.norm(plan.sum(axis=0) - 1 / 7) < 1e-9
    np.testing.assert_allclose(plan.sum(axis=1), 1 / 30, atol=1e-15)


def test_sinkhorn_rows_are_exact_after_any_number_of_iterations(rng):
    # the row update comes last, as in TemporalOT's release: rows carry exactly 1/T
    plan = ot_plan(rng.random((2, 40, 9)), reg=0.01, max_iter=5, warn=False)
    np.testing.assert_allclose(plan.sum(axis=2), 1 / 40, rtol=1e-12)


def test_temporal_ot_mask_by_hand():
    # T = 7, M = 3: runs of 2, 2, 3 learner frames (the leftover row goes to the last column)
    diagonal = np.zeros((7, 3), dtype=bool)
    diagonal[[0, 1], 0] = diagonal[[2, 3], 1] = diagonal[[4, 5, 6], 2] = True
    np.testing.assert_array_equal(temporal_ot_mask(7, 3, 0), diagonal)
    widened = diagonal.copy()
    widened[[0, 1], 1] = widened[[2, 3], 0] = widened[[2, 3], 2] = widened[[4, 5, 6], 1] = True
    np.testing.assert_array_equal(temporal_ot_mask(7, 3, 1), widened)
    assert temporal_ot_mask(120, 10, 10).all()
    assert temporal_ot_mask(120, 10, 2).sum() == 12 * (3 + 4 + 5 + 5 + 5 + 5 + 5 + 5 + 4 + 3)
    np.testing.assert_array_equal(
        temporal_ot_mask(20, 20, 3), np.abs(np.subtract.outer(np.arange(20), np.arange(20))) <= 3
    )


def test_temporal_ot_mask_with_more_demo_frames_than_learner_frames_is_pinned():
    # T = 3, M = 7 (the release's mask is broken here): our choice splits the demo frames into
    # runs of 2, 2, 3, one per learner frame (the leftover frame to the last row)
    expected = np.array(
        [
            [1, 1, 0, 0, 0, 0, 0],
            [0, 0, 1, 1, 0, 0, 0],
            [0, 0, 0, 0, 1, 1, 1],
        ],
        dtype=bool,
    )
    np.testing.assert_array_equal(temporal_ot_mask(3, 7, 0), expected)
    np.testing.assert_array_equal(
        temporal_ot_mask(3, 7, 1),
        np.array(
            [
                [1, 1, 1, 0, 0, 0, 0],
                [0, 1, 1, 1, 1, 0, 0],
                [0, 0, 0, 1, 1, 1, 1],
            ],
            dtype=bool,
        ),
    )


@pytest.mark.parametrize("shape", [(1, 1), (1, 6), (6, 1), (5, 13), (13, 5), (8, 60), (88, 60)])
def test_temporal_ot_mask_always_leaves_every_frame_a_cell(shape):
    for width in (0, 1, 10):
        mask = temporal_ot_mask(*shape, width)
        assert mask.any(axis=1).all() and mask.any(axis=0).all()


@pytest.mark.parametrize(
    ("shape", "width", "feasible"),
    [
        ((120, 10), 0, True),
        ((12, 36), 0, True),
        ((13, 5), 0, False),
        ((13, 5), 1, True),
        ((88, 60), 10, False),
        ((88, 60), 14, True),
    ],
)
def test_temporal_ot_mask_feasibility_matches_a_linear_program(shape, width, feasible):
    from scipy.optimize import linprog

    mask = temporal_ot_mask(*shape, width)
    cells = np.argwhere(mask)
    n_rows, n_cols = shape
    equalities = np.zeros((n_rows + n_cols, len(cells)))
    equalities[cells[:, 0], np.arange(len(cells))] = 1
    equalities[n_rows + cells[:, 1], np.arange(len(cells))] = 1
    marginals = np.r_[np.full(n_rows, 1 / n_rows), np.full(n_cols, 1 / n_cols)]
    lp = linprog(np.zeros(len(cells)), A_eq=equalities, b_eq=marginals, bounds=(0, None))
    assert (lp.status == 0) == feasible
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        plan = ot_plan(np.zeros(shape), reg=0.05, mask=mask, max_iter=5000)
    assert bool(caught) != feasible  # Sinkhorn converges exactly when a plan exists
    assert (plan[~mask] == 0).all()
    np.testing.assert_allclose(plan.sum(axis=1), 1 / n_rows, rtol=1e-12)
