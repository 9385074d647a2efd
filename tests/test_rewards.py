"""sequence_reward: hand-computed cases, the paper's Propositions 1-3, validation."""

import itertools
import math

import numpy as np
import pytest

from conftest import grid_paths
from seqreward import METHODS, coupling, dtw, sequence_reward
from seqreward.rewards import gate_bonus, progress_bonus


def manhattan_cost(cells, demo):
    cells = np.asarray(cells, dtype=float)
    demo = np.asarray(demo, dtype=float)
    return np.abs(cells[..., :, None, :] - demo[None, :, :]).sum(-1)


def test_dtw_reward_by_hand():
    # learner 0,1,2,3 vs demo 1,3: DTW path (0,0),(1,0),(2,1),(3,1); costs 1,0,1,0
    cost = np.abs(np.arange(4.0)[:, None] - np.array([1.0, 3.0])[None, :])
    np.testing.assert_allclose(dtw(cost)[0], 2.0)
    rewards = sequence_reward(cost, "dtw", transform="linear", max_cost=3)
    np.testing.assert_allclose(rewards, [2 / 3, 1, 2 / 3, 1])
    np.testing.assert_allclose(sequence_reward(cost, "dtw"), np.exp([-1, 0, -1, 0]))


def test_dtw_plus_bonus_by_hand():
    # learner 0, 1, 2.6, 3 vs demo 1, 3: path (0,0),(1,0),(2,1),(3,1), so the matched demo frames
    # are 0, 0, 1, 1 and the progress at step 2 adds r[1] from step 2 on
    cost = np.abs(np.array([0.0, 1.0, 2.6, 3.0])[:, None] - np.array([1.0, 3.0])[None, :])
    r = np.array([2 / 3, 1, 2.6 / 3, 1])
    plus = sequence_reward(cost, "dtw+", transform="linear", max_cost=3)
    np.testing.assert_allclose(plus, r + np.array([0, 0, r[1], r[1]]))
    normalised = sequence_reward(cost, "dtw+", transform="linear", max_cost=3, bonus_normalize=True)
    np.testing.assert_allclose(normalised, plus / 2)


def test_gated_bonus_by_hand():
    # the case above: the running best reward is 2/3, 1, 1, 1, so step 2 holds 2.6/3 of its best
    # match and its bonus r[1] = 1 is paid at 2.6/3; step 3 is back at the best and is paid in full
    cost = np.abs(np.array([0.0, 1.0, 2.6, 3.0])[:, None] - np.array([1.0, 3.0])[None, :])
    r = np.array([2 / 3, 1, 2.6 / 3, 1])
    gated = sequence_reward(cost, "dtw+", transform="linear", max_cost=3, bonus_gate=True)
    np.testing.assert_allclose(gated, r + np.array([0, 0, 2.6 / 3, 1]))


def test_gated_bonus_fades_after_the_learner_leaves_the_demo():
    # the learner walks the demo 0..4 on a line, then falls to 20 and stays there: the paper's
    # bonus keeps paying what was earned, the gated one pays it at the fallen step's share
    demo = np.arange(5.0)
    learner = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 20.0, 20.0, 20.0])
    cost = np.abs(learner[:, None] - demo[None, :])
    plain = sequence_reward(cost, "dtw")
    plus = sequence_reward(cost, "dtw+")
    gated = sequence_reward(cost, "dtw+", bonus_gate=True)
    np.testing.assert_allclose(gated[:5], plus[:5])  # every step before the fall is its best
    assert np.all(plus[5:] - plain[5:] >= 4 * np.exp(-0.0) - 1e-12)  # four progress steps paid
    assert np.all(gated[5:] - plain[5:] < 1e-6)  # exp(-16) of the bonus is left


def test_gate_bonus_leaves_zero_where_no_reward_yet():
    bonus = np.array([[0.0, 1.0, 2.0]])
    np.testing.assert_allclose(gate_bonus(bonus, np.array([[0.0, 0.0, 0.5]])), [[0.0, 0.0, 2.0]])


def test_forward_and_any_change_bonus_differ_on_backward_moves():
    r = np.array([[1.0, 2.0, 3.0, 4.0, 5.0]])
    matched = np.array([0, 2, 1, 2, 3])  # forward: progress at 1 and 4; any-change: at 1, 2, 3, 4
    alignment = np.eye(4)[matched][None]
    np.testing.assert_allclose(progress_bonus(r, alignment, "forward")[0], [0, 1, 1, 1, 5])
    np.testing.assert_allclose(progress_bonus(r, alignment, "any-change")[0], [0, 1, 3, 6, 10])


def test_orca_coverage_by_hand():
    # similarity = exp(-cost): frame 0 is matched at step 0 (0.5), frame 1 at step 2 (0.8); at
    # step 3 the learner leaves frame 1 (0.1): the release's reward falls, the monotone one stays
    similarity = np.array([[0.5, 0.1], [0.2, 0.3], [0.2, 0.8], [0.2, 0.1]])
    rewards = sequence_reward(-np.log(similarity), "orca")
    np.testing.assert_allclose(rewards, [0.05, 0.15, 0.4, 0.05])
    monotone = sequence_reward(-np.log(similarity), "orca", monotone=True)
    np.testing.assert_allclose(monotone, [0.05, 0.15, 0.4, 0.4])


def test_orca_with_one_demo_frame_is_its_similarity():
    cost = np.array([[0.5], [0.1], [2.0]])
    np.testing.assert_allclose(sequence_reward(cost, "orca"), np.exp(-cost[:, 0]))
    np.testing.assert_allclose(
        sequence_reward(cost, "orca", monotone=True), np.exp(-np.array([0.5, 0.1, 0.1]))
    )


def test_temporal_ot_with_a_wide_band_is_entropic_ot():
    rng = np.random.default_rng(0)
    cost = rng.random((12, 4))
    converged = {"context": 1, "max_iter": 5000}
    for band in ("release", "time"):
        wide = coupling(cost, "temporal-ot", width=100, eps=0.05, band=band, **converged)
        free = coupling(cost, "ot", reg=0.05)
        np.testing.assert_allclose(wide, free, atol=1e-8)
    narrow = coupling(cost, "temporal-ot", width=0, eps=0.05, band="time", **converged)
    assert (narrow[:3, 1:] < 1e-12).all() and (narrow[-3:, :-1] < 1e-12).all()


def test_temporal_ot_positive_forms_row_normalise_the_plan():
    rng = np.random.default_rng(1)
    cost = rng.random((15, 6))
    plan = coupling(cost, "temporal-ot")
    context = coupling(cost, "temporal-ot", context=1)
    assert not np.allclose(plan, context)  # the default averages the cost over 3 frames
    raw = -(cost * context).sum(axis=1)
    np.testing.assert_allclose(sequence_reward(cost, "temporal-ot", context=1), raw)
    weighted = raw / context.sum(axis=1)
    np.testing.assert_allclose(
        sequence_reward(cost, "temporal-ot", context=1, transform="exp"), np.exp(weighted)
    )
    np.testing.assert_allclose(
        sequence_reward(cost, "temporal-ot", context=1, transform="linear", max_cost=2),
        (2 + weighted) / 2,
    )


def test_whole_number_options_accept_integral_floats_as_the_cli_parses_them():
    cost = np.random.default_rng(2).random((9, 4))
    np.testing.assert_array_equal(
        sequence_reward(cost, "temporal-ot", context=3.0, max_iter=100.0, width=10.0),
        sequence_reward(cost, "temporal-ot"),
    )


def test_transform_none_is_the_coupling_weighted_negative_cost():
    cost = np.abs(np.arange(4.0)[:, None] - np.array([1.0, 3.0])[None, :])
    # DTW path (0,0),(1,0),(2,1),(3,1): one matched cell per row, costs 1, 0, 1, 0
    np.testing.assert_allclose(sequence_reward(cost, "dtw", transform="none"), [-1, 0, -1, 0])


def test_context_averages_forward_shifted_frames_of_both_sequences():
    cost = np.arange(12.0).reshape(4, 3)  # cost[t, j] = 3t + j
    # context 2: mean of cost[t, j] and cost[min(t+1, 3), min(j+1, 2)]
    expected = np.array(
        [[(3 * t + j + 3 * min(t + 1, 3) + min(j + 1, 2)) / 2 for j in range(3)] for t in range(4)]
    )
    np.testing.assert_allclose(coupling(cost, "dtw", context=2), coupling(expected, "dtw"))
    np.testing.assert_allclose(
        sequence_reward(cost, "dtw", context=2, transform="none"),
        sequence_reward(expected, "dtw", transform="none"),
    )


# --- Proposition 2: OT cannot tell a trajectory from its reversal -------------------------------


def test_prop2_ot_gives_a_trajectory_and_its_reversal_the_same_total_reward():
    # Fig. 2: clockwise visits (0,3) then (2,3); counter-clockwise the same cells reversed.
    demo = [(0, 3), (2, 3)]
    clockwise = [(0, 0), (0, 1), (0, 2), (0, 3), (0, 4), (1, 4), (2, 4), (2, 3)]
    cost = manhattan_cost(clockwise, demo)
    forward = sequence_reward(cost, "ot", transform="linear", max_cost=6)
    backward = sequence_reward(cost[::-1], "ot", transform="linear", max_cost=6)
    np.testing.assert_allclose(forward.sum(), backward.sum())
    sdtw_forward = sequence_reward(cost, "sdtw", transform="linear", max_cost=6)
    sdtw_backward = sequence_reward(cost[::-1], "sdtw", transform="linear", max_cost=6)
    assert sdtw_forward.sum() > sdtw_backward.sum() + 0.1


def test_prop2_holds_for_any_permutation_of_the_learner_frames():
    rng = np.random.default_rng(3)
    for _ in range(20):
        cost = rng.random((9, 4))
        order = rng.permutation(9)
        rewards = sequence_reward(cost, "ot")
        # costs are continuous, so the plan is unique and rewards permute with the frames
        np.testing.assert_allclose(sequence_reward(cost[order], "ot"), rewards[order], atol=1e-12)


# --- Proposition 3: DTW has optimal trajectories that never reach the last demo state -----------


def test_prop3_dtw_optimum_that_misses_the_last_demo_state():
    """Every two-frame demonstration on the open 3x5 grid, learner of 5 steps from (1, 0).

    Wherever the proposition's assumption holds (some DTW-optimal trajectory visits every demo
    state) and the last two demo states are at least 2 apart, a DTW-optimal trajectory that never
    reaches the last state exists. The proof needs that distance >= 2 (its adversary ends
    d_rem - 1 cells from the goal); with d_rem == 1 we measured counterexamples, kept below.
    """
    paths = np.array(list(grid_paths((1, 0), 5, 3, 5)))
    cells = [(r, c) for r in range(3) for c in range(5)]
    checked = 0
    for demo in itertools.permutations(cells, 2):
        values, _ = dtw(manhattan_cost(paths, demo))
        optimal = np.isclose(values, values.min())
        visits = [(paths == np.array(cell)).all(-1).any(-1) for cell in demo]
        if not (optimal & visits[0] & visits[1]).any():
            continue
        d_rem = abs(demo[0][0] - demo[1][0]) + abs(demo[0][1] - demo[1][1])
        misses_last = (optimal & ~visits[1]).any()
        if d_rem >= 2:
            assert misses_last, demo
            checked += 1
        elif demo == ((2, 1), (2, 2)):
            assert not misses_last  # one such case, pinned
    assert checked >= 30


# --- Proposition 1: the bonus ranks progress above lingering ------------------------------------


def _progress_and_linger_rewards(method: str, transform: str, gate: bool) -> tuple[float, float]:
    """Demo 0 -> 10 on a line; the learner lingers at 0 for two steps, then at step t = 2 either
    stays (o-) or moves to 6 (o+), and both continue to 10. Checks the proposition's setup and
    returns the "+" rewards (progress, linger) at t."""
    demo = np.array([0.0, 10.0])
    t = 2
    options = {"transform": transform, "max_cost": 10.0} if transform == "linear" else {}
    plain = method.rstrip("+")
    results = {}
    for name, frame in (("linger", 0.0), ("progress", 6.0)):
        learner = np.array([0.0, 0.0, frame, 10.0, 10.0])
        cost = np.abs(learner[:, None] - demo[None, :])
        matched = coupling(cost, method, **options).argmax(axis=1)
        results[name] = (
            matched,
            sequence_reward(cost, plain, **options),
            sequence_reward(cost, method, **options, bonus_gate=gate),
        )
    linger_match, linger_plain, linger_plus = results["linger"]
    progress_match, progress_plain, progress_plus = results["progress"]
    # the proposition's setup: same match before t; (8) and (10) at t; (9) for the lingering frame
    assert linger_match[t - 1] == progress_match[t - 1] == 0
    assert linger_match[t] == 0 and progress_match[t] == 1
    assert linger_plain[t] <= linger_plain[t - 1]
    assert progress_plain[t] < linger_plain[t]  # the plain reward prefers lingering
    return progress_plus[t], linger_plus[t]


@pytest.mark.parametrize("method", ["sdtw+", "dtw+"])
@pytest.mark.parametrize("transform", ["linear", "exp"])
def test_prop1_progressing_frame_beats_lingering_frame(method, transform):
    progress, linger = _progress_and_linger_rewards(method, transform, gate=False)
    assert progress > linger  # the "+" reward prefers progress


@pytest.mark.parametrize("method", ["sdtw+", "dtw+"])
def test_gated_bonus_gives_up_proposition_1(method):
    # the gate pays the bonus at the share of the best match a step holds, so a progress step
    # that matches worse than the lingering frame (cost 4 against 0) loses its bonus with it
    progress, linger = _progress_and_linger_rewards(method, "exp", gate=True)
    assert progress < linger


def _nearest_by_loop(cost: np.ndarray, tau: float) -> tuple[np.ndarray, np.ndarray]:
    """The nearest-frame coupling and exp reward, one learner step and one demo frame at a
    time: weight 1/k on each of the k demo frames at the row's minimum cost."""
    n_steps, n_frames = cost.shape
    plan = np.zeros((n_steps, n_frames))
    rewards = np.zeros(n_steps)
    for t in range(n_steps):
        best = min(cost[t, j] for j in range(n_frames))
        ties = [j for j in range(n_frames) if cost[t, j] == best]
        for j in ties:
            plan[t, j] = 1.0 / len(ties)
        rewards[t] = math.exp(-best / tau)
    return plan, rewards


@pytest.mark.parametrize("tau", [0.1, 1.0, 3.0])
def test_nearest_matches_a_brute_force_loop(tau):
    rng = np.random.default_rng(11)
    # whole numbers in 0..3 make exact ties common, so their even split is exercised
    cost = rng.integers(0, 4, size=(20, 6)).astype(np.float64)
    cost[4] = 2.0  # a row of six ties
    plan, rewards = _nearest_by_loop(cost, tau)
    np.testing.assert_array_equal(coupling(cost, "nearest"), plan)
    np.testing.assert_allclose(sequence_reward(cost, "nearest", tau=tau), rewards, rtol=1e-12)
    np.testing.assert_allclose(coupling(cost, "nearest")[4], np.full(6, 1 / 6))
    # transform="none": minus the nearest cost itself
    np.testing.assert_allclose(
        sequence_reward(cost, "nearest", transform="none"), -cost.min(axis=1), rtol=1e-12
    )


# --- options and validation ---------------------------------------------------------------------


def test_every_method_is_registered_with_a_summary():
    assert set(METHODS) == {"ot", "dtw", "sdtw", "dtw+", "sdtw+", "temporal-ot", "orca", "nearest"}
    assert all(m.summary for m in METHODS.values())
    releases = {name: m.release for name, m in METHODS.items() if m.release}
    assert releases == {"temporal-ot": "fuyw/TemporalOT", "orca": "portal-cornell/orca"}


def test_float32_in_float32_out_and_batches():
    rng = np.random.default_rng(5)
    cost = rng.random((3, 10, 4)).astype(np.float32)
    for method in METHODS:
        rewards = sequence_reward(cost, method)
        assert rewards.shape == (3, 10) and rewards.dtype == np.float32


@pytest.mark.parametrize(
    ("method", "options", "message"),
    [
        ("sdtw++", {}, "valid methods are 'ot', 'dtw'"),
        ("ot", {"gamma": 1.0}, "does not take option"),
        ("sdtw", {"transform": "linear"}, "needs max_cost"),
        ("sdtw", {"transform": "log"}, "unknown transform 'log'"),
        ("sdtw", {"gamma": -1.0}, "gamma must be"),
        ("sdtw", {"tau": 0.0}, "tau must be"),
        ("sdtw+", {"bonus": "backward"}, "unknown bonus"),
        ("sdtw+", {"bonus_gate": "yes"}, "bonus_gate must be True or False"),
        ("dtw", {"bonus_gate": True}, "does not take option"),
        ("dtw", {"transform": "linear", "max_cost": 0.5}, "linear transform would give negative"),
        ("temporal-ot", {"eps": 0.0}, "eps must be"),
        ("temporal-ot", {"band": "wide"}, "unknown band 'wide'"),
        ("temporal-ot", {"max_iter": 0}, "max_iter must be"),
        ("temporal-ot", {"width": 2.5}, "pass an integer"),
        ("orca", {"transform": "none"}, "needs a similarity"),
        ("sdtw+", {"transform": "none"}, "needs non-negative rewards"),
        ("dtw", {"context": 0}, "context must be"),
        ("orca", {"monotone": True, "gamma": 1.0}, "does not take option"),
    ],
)
def test_bad_options_are_rejected_with_a_clear_error(method, options, message):
    cost = np.abs(np.arange(4.0)[:, None] - np.array([1.0, 3.0])[None, :])
    with pytest.raises(ValueError, match=message):
        sequence_reward(cost, method, **options)


@pytest.mark.parametrize("method", ["ot", "temporal-ot", "orca", "dtw+", "sdtw+"])
def test_float32_costs_give_the_float64_rewards_rounded_once(method):
    """A float32 cost is matched in float64 and only the rewards are rounded back: equal, bit
    for bit, to the float64 rewards of the same (rounded) costs cast to float32, and within
    float32 precision of the rewards of the unrounded float64 costs."""
    cost64 = np.random.default_rng(3).random((3, 12, 9)) * 3.0
    cost32 = cost64.astype(np.float32)
    rewards32 = sequence_reward(cost32, method)
    assert rewards32.dtype == np.float32
    expected = sequence_reward(cost32.astype(np.float64), method).astype(np.float32)
    np.testing.assert_array_equal(rewards32, expected)
    reference = sequence_reward(cost64, method)
    assert np.abs(rewards32 - reference).max() <= 1e-6 * np.abs(reference).max()
