"""Euclidean state distances against scipy's cdist, an independent implementation."""

import numpy as np
import pytest
from scipy.spatial.distance import cdist

from seqreward.distance import euclidean_distance, squared_euclidean_distance

PAIRS = [(euclidean_distance, "euclidean"), (squared_euclidean_distance, "sqeuclidean")]


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize(("distance", "metric"), PAIRS, ids=["euclidean", "squared"])
def test_unbatched_matches_cdist(distance, metric, dtype, rng):
    learner = rng.normal(size=(7, 5)).astype(dtype)
    demo = rng.normal(size=(4, 5)).astype(dtype)
    cost = distance(learner, demo)
    assert cost.shape == (7, 4) and cost.dtype == np.float64
    expected = cdist(learner.astype(np.float64), demo.astype(np.float64), metric)
    np.testing.assert_allclose(cost, expected, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize(("distance", "metric"), PAIRS, ids=["euclidean", "squared"])
def test_batched_matches_cdist_per_episode(distance, metric, dtype, rng):
    learner = rng.normal(size=(3, 6, 4)).astype(dtype)  # (B, T, D)
    demo = rng.normal(size=(9, 4)).astype(dtype)
    cost = distance(learner, demo)
    assert cost.shape == (3, 6, 9)
    for b in range(3):
        expected = cdist(learner[b].astype(np.float64), demo.astype(np.float64), metric)
        np.testing.assert_allclose(cost[b], expected, rtol=1e-12, atol=1e-12)
    deeper = distance(learner.reshape(3, 1, 6, 4), demo)  # any leading axes
    np.testing.assert_array_equal(deeper, cost[:, None])


def test_identical_frames_are_exactly_zero_and_chunks_agree(rng, monkeypatch):
    demo = rng.normal(size=(5, 3)) * 1e4  # large norms: an expansion formula would not give 0
    np.testing.assert_array_equal(
        euclidean_distance(demo[[4, 0, 2]], demo)[[0, 1, 2], [4, 0, 2]], 0
    )
    import seqreward.distance.euclidean as module

    learner = rng.normal(size=(2, 11, 3))
    whole = squared_euclidean_distance(learner, demo)
    monkeypatch.setattr(module, "_CHUNK_ELEMENTS", 7)  # one learner row per chunk
    chunked = squared_euclidean_distance(learner, demo)
    expected = cdist(learner.reshape(-1, 3), demo, "sqeuclidean").reshape(2, 11, 5)
    np.testing.assert_array_equal(chunked, whole)
    np.testing.assert_allclose(whole, expected, rtol=1e-12)


@pytest.mark.parametrize("distance", [euclidean_distance, squared_euclidean_distance])
def test_bad_shapes_name_the_argument(distance):
    with pytest.raises(ValueError, match=r"learner must have shape \(T, D\)"):
        distance(np.zeros(3), np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"demo must have shape \(M, D\)"):
        distance(np.zeros((4, 3)), np.zeros((2, 2, 3)))
    with pytest.raises(ValueError, match="same state dimension D"):
        distance(np.zeros((4, 3)), np.zeros((2, 5)))
    with pytest.raises(ValueError, match="demo must be a real-valued array"):
        distance(np.zeros((4, 3)), np.array([["a", "b", "c"]]))
    with pytest.raises(ValueError, match="learner must be real-valued"):
        distance(np.zeros((4, 3), dtype=complex), np.zeros((2, 3)))
