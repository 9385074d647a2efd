"""The diagnosis: references made from a demo, flags that are the paper's propositions, auto
temperatures, the command, and Meta-World's env mode against the committed audit."""

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from seqreward import diagnose, sequence_reward
from seqreward.diagnosis import Reference, RewardVariant, demo_references, time_warp
from seqreward.diagnosis.references import NEAR_STEPS, demo_step, near_demo_references
from seqreward.distance import demo_cost_scale, euclidean_distance
from seqreward.rewards.methods import AUTO_FACTORS

REPO = Path(__file__).resolve().parent.parent

# A demo written by hand, not from any env: a point jumping 3 cells at a time along a line
# (the setting of the paper's Props. 2 and 3: the demo moves several cells per step).
LINE = np.array([[0], [3], [6], [9], [12]])


def manhattan(learner: np.ndarray, demo: np.ndarray) -> np.ndarray:
    return np.abs(np.asarray(learner, float)[..., :, None, :] - demo[None, :, :]).sum(-1)


def _summary(diagnosis, method):
    (row,) = [s for s in diagnosis.summary if s["method"] == method]
    return row


def test_demo_cost_scale_is_the_median_moving_step():
    demo = np.array([[0.0], [1.0], [1.0], [3.0], [7.0]])  # steps 1, 0 (repeat), 2, 4
    assert demo_cost_scale(demo, euclidean_distance) == 2.0  # median of 1, 2, 4
    with pytest.raises(ValueError, match="never moves"):
        demo_cost_scale(np.zeros((4, 2)), euclidean_distance)


def test_time_warp_interpolates_floats_and_picks_frames_for_integers():
    demo = np.array([[0.0, 0.0], [2.0, 4.0], [4.0, 0.0]])
    np.testing.assert_allclose(
        time_warp(demo, np.array([0.0, 0.25, 0.5, 0.875, 1.0])),
        [[0, 0], [1, 2], [2, 4], [3.5, 1], [4, 0]],
    )
    cells = time_warp(LINE, np.array([0.0, 0.3, 0.6, 1.0]))  # positions 0, 1.2, 2.4, 4
    assert cells.dtype == LINE.dtype
    np.testing.assert_array_equal(cells[:, 0], [0, 3, 6, 12])


def test_demo_references_follow_their_progress_curves():
    demo = np.linspace(0.0, 1.0, 11)[:, None]  # frame j sits at j / 10
    refs = {r.name: r for r in demo_references(demo, 21)}
    true = refs["true"].frames[0, :, 0]
    np.testing.assert_allclose(true, np.linspace(0, 1, 21))
    np.testing.assert_allclose(refs["reversed"].frames[0, :, 0], true[::-1])
    np.testing.assert_allclose(refs["stops at 50%"].frames[0, :, 0], np.minimum(true, 0.5))
    np.testing.assert_allclose(refs["never moves"].frames[0, :, 0], 0.0)
    stall = refs["stalls before the end"].frames[0, :, 0]
    assert stall[-2] == 0.75 and stall[-1] == 0.875
    assert refs["true"].role == "true" and refs["twice the pace, then held"].role == "neutral"
    assert {r.kind for r in refs.values()} == {"", "stops", "reversed", "stalls"}
    with pytest.raises(ValueError, match="M >= 2"):
        demo_references(demo[:1], 21)


def test_ot_is_flagged_order_blind_and_dtw_pays_stalling_on_a_hand_written_demo():
    diagnosis = diagnose(
        LINE,
        manhattan,
        episode_length=20,
        methods=["ot", "dtw", "sdtw+"],
        factors=[1.0],
    )
    assert diagnosis.cost_scale == 3.0
    ot, dtw, sdtw_plus = (_summary(diagnosis, m) for m in ("ot", "dtw", "sdtw+"))
    assert "order-blind" in ot["flags"] and "order-blind" not in dtw["flags"]
    assert "pays-stalling" in dtw["flags"] and "pays-stalling" not in sdtw_plus["flags"]
    # the independent truths behind the flags: Prop. 2, OT's undiscounted return of the
    # reversed episode equals the true one's; Prop. 3, DTW pays the stalled episode exactly as
    # much (every frame on a demo cell: cost 0, reward 1 per step)
    refs = {r.name: r.frames for r in demo_references(LINE, 20)}
    tau = 3.0
    total = {
        name: sequence_reward(manhattan(refs[name], LINE), "ot", tau=tau).sum()
        for name in ("true", "reversed")
    }
    assert math.isclose(total["true"], total["reversed"], rel_tol=1e-9)
    stalled = sequence_reward(manhattan(refs["stalls before the end"], LINE), "dtw", tau=tau)
    np.testing.assert_allclose(stalled, 1.0)
    # SDTW+ ranks the true episode first and is recommended (Prop. 1's progress bonus)
    assert sdtw_plus["rank"] == 1 and not sdtw_plus["flags"]
    assert diagnosis.recommendation["method"] == "sdtw+"


def test_orca_return_vanishes_at_a_low_temperature_on_a_long_demo():
    demo = np.linspace(0.0, 1.0, 60)[:, None] * np.array([[1.0, 0.5]])
    diagnosis = diagnose(
        demo, euclidean_distance, episode_length=60, methods=["orca"], factors=[0.3, 100.0]
    )
    low, high = diagnosis.summary
    # at 0.3 x the scale every stopped episode's coverage product is below the 1e-5 guard
    stopped = [
        r["undiscounted"]
        for r in diagnosis.rows
        if r["factor"] == 0.3 and r["reference"].startswith("stops")
    ]
    assert max(stopped) < 1e-5 and "vanishing-return" in low["flags"]
    assert "vanishing-return" not in high["flags"]


def test_references_need_exactly_one_true_episode():
    frames = np.zeros((1, 6, 1))
    with pytest.raises(ValueError, match="exactly one with role 'true'"):
        diagnose(LINE, manhattan, [Reference("a", frames, "fails")], factors=[1.0])
    with pytest.raises(ValueError, match="role must be one of"):
        Reference("a", frames, "best")


def test_auto_temperatures_are_factors_of_the_cost_scale():
    cost = np.random.default_rng(0).random((12, 5))
    scale = 0.37
    for name, method in (("gamma", "sdtw+"), ("tau", "orca"), ("eps", "temporal-ot")):
        auto = sequence_reward(cost, method, **{name: "auto"}, cost_scale=scale)
        given = sequence_reward(cost, method, **{name: AUTO_FACTORS[name] * scale})
        np.testing.assert_array_equal(auto, given)
    with pytest.raises(ValueError, match="gamma='auto' needs cost_scale"):
        sequence_reward(cost, "sdtw+", gamma="auto")


def test_explicit_variants_are_diagnosed_as_given():
    variant = RewardVariant("dtw", {"transform": "linear", "max_cost": 12.0})
    (row,) = diagnose(LINE, manhattan, episode_length=20, variants=[variant]).summary
    assert row["temperature"] == "default" and row["factor"] == ""


def test_diagnose_command_writes_its_tables_and_refuses_a_nan_demo(tmp_path, capsys):
    from seqreward.cli import main

    demo = np.stack([np.linspace(0, 1, 15), np.linspace(0, 1, 15) ** 2], axis=1)
    np.save(tmp_path / "demo.npy", demo)
    out = tmp_path / "diag"
    code = main(
        [
            "diagnose",
            "--demo",
            str(tmp_path / "demo.npy"),
            "--episode-length",
            "30",
            "--methods",
            "ot",
            "sdtw+",
            "--factors",
            "1",
            "3",
            "--out",
            str(out),
            "--no-progress",
        ]
    )
    printed = capsys.readouterr().out
    assert code == 0 and "recommendation:" in printed
    with open(out / "diagnosis.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert {"method", "temperature", "reference", "return", "rank", "flags"} <= set(rows[0])
    near = len(NEAR_STEPS)  # the near-demo references diagnose adds
    assert len(rows) == 2 * 2 * (len(demo_references(demo, 30)) + near)
    assert {r["flags"] for r in rows if r["method"] == "ot"} == {"order-blind"}
    assert (out / "diagnosis.png").stat().st_size > 10_000
    demo[4, 1] = np.nan
    np.save(tmp_path / "bad.npy", demo)
    code = main(["diagnose", "--demo", str(tmp_path / "bad.npy"), "--episode-length", "30"])
    err = capsys.readouterr().err
    assert code == 2 and "non-finite values in frame(s) [4]" in err


def test_metaworld_diagnosis_reproduces_the_committed_audit_ranks():
    """``diagnose metaworld`` on the audit's references and rewards gives the ranks of the
    committed ``docs/metaworld/audit-button-press/audit_summary.csv`` (written by the audit
    command, ``docs/tables.yaml``)."""
    from seqreward.envs.metaworld.run import MetaWorldConfig, diagnosis_setup

    config = MetaWorldConfig(task="button-press", reward="ot", misalign="medium")
    setup = diagnosis_setup(config, seeds=(1, 2, 3, 4, 5))
    audit = {
        "sdtw+ (gamma=5)": ("sdtw+", {"gamma": 5.0}),
        "sdtw+ (gamma=0.1)": ("sdtw+", {"gamma": 0.1}),
        "ot": ("ot", {}),
        "dtw": ("dtw", {}),
        "temporal-ot": ("temporal-ot", {}),
        "orca (tau=0.3)": ("orca", {"tau": 0.3}),
    }
    variants = [RewardVariant(m, {**setup.options[m], **opts}) for m, opts in audit.values()]
    diagnosis = diagnose(setup.demo, setup.distance, setup.references, variants=variants)
    path = REPO / "docs/metaworld/audit-button-press/audit_summary.csv"
    with open(path, newline="") as f:
        committed = {r["reward"]: r for r in csv.DictReader(f)}
    for label, summary in zip(audit, diagnosis.summary, strict=True):
        assert f"{summary['rank']} of {summary['ranked']}" == committed[label]["expert rank"]
        assert f"{summary['margin']:+.2f}" == committed[label]["expert margin"], label
    # each reward's own row is at what `train metaworld --reward R` trains with (the test
    # below): ORCA at its tuned tau, SDTW+ at its gamma, the grid's options untouched
    configured = {v.method: dict(v.options) for v in setup.variants}
    assert configured["orca"]["tau"] == 0.3 and configured["sdtw+"]["gamma"] == 0.1
    assert configured["temporal-ot"]["eps"] == 0.03 and configured["ot"]["tau"] == 0.1
    assert "gamma" not in setup.options["sdtw+"] and setup.options["orca"]["tau"] == 0.1


def test_sequence_reward_resolves_auto_temperatures_from_its_demo():
    from seqreward.integration import SequenceReward

    demo = np.array([[0.0, 0.0], [0.0, 2.0], [0.0, 3.0], [0.0, 7.0]])  # steps 2, 1, 4: median 2
    reward = SequenceReward(demo, euclidean_distance, "sdtw+", gamma="auto", tau="auto")
    frames = np.random.default_rng(1).random((2, 9, 2)) * 7
    given = SequenceReward(
        demo,
        euclidean_distance,
        "sdtw+",
        gamma=AUTO_FACTORS["gamma"] * 2.0,
        tau=AUTO_FACTORS["tau"] * 2.0,
    )
    np.testing.assert_array_equal(reward(frames), given(frames))


def test_nearest_is_in_the_audit_and_has_a_colour_of_its_own():
    from seqreward.envs.metaworld.policy_audit import reward_variants
    from seqreward.experiments.report import method_colors
    from seqreward.rewards import METHODS

    assert "nearest" in reward_variants(["nearest", "orca"], {})
    colours = method_colors(list(METHODS))
    assert len(set(colours.values())) == len(METHODS)  # eight methods, eight colours


def test_the_heatmap_has_a_colour_bar_a_highlighted_recommendation_and_no_cut_label(
    tmp_path, monkeypatch
):
    """Every text of the figure (tick labels with flags, the title, the note) lies inside it,
    the colour bar says what the colours are, the recommended row is outlined and bold, and the
    unranked columns say so."""
    from seqreward.diagnosis import output

    figures = []
    monkeypatch.setattr(output, "save_figure", lambda path, fig, **kw: figures.append(fig))
    demo = np.cumsum(np.random.default_rng(0).normal(size=(20, 3)), axis=0)
    diagnosis = diagnose(demo, euclidean_distance, episode_length=40)
    output.plot_diagnosis(diagnosis, tmp_path / "d.png", title="demo.npy: a long title " * 3)
    (fig,) = figures
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    frame = fig.bbox
    texts = [t for ax in fig.axes for t in ax.get_xticklabels() + ax.get_yticklabels()]
    texts += [fig.axes[0].title, *fig.texts]
    for text in (t for t in texts if t.get_text()):
        box = text.get_window_extent(renderer)
        assert frame.x0 - 1 <= box.x0 and box.x1 <= frame.x1 + 1, text.get_text()
        assert frame.y0 - 1 <= box.y0 and box.y1 <= frame.y1 + 1, text.get_text()
    bars = [ax for ax in fig.axes[1:] if ax.get_ylabel()]
    assert len(bars) == 1 and "scaled per reward" in bars[0].get_ylabel()
    heat = fig.axes[0]
    bold = [t.get_text() for t in heat.get_yticklabels() if t.get_fontweight() == "bold"]
    assert len(bold) == 1 and bold[0].startswith("recommended: ")
    assert any("(not ranked)" in t.get_text() for t in heat.get_xticklabels())


def test_a_transposed_or_mostly_still_demo_is_warned_about_and_a_moving_one_is_not(tmp_path):
    """The still demo of the newcomer's report: 38 of 50 frames nearly still (1e-4 steps) among
    unit steps; its median step falls ~10^4-fold, and the warning says so."""
    from seqreward.diagnosis.core import demo_warnings

    walk = np.cumsum(np.random.default_rng(0).normal(size=(50, 3)), axis=0)
    assert demo_warnings(walk, euclidean_distance) == []
    (transposed,) = demo_warnings(walk.T, euclidean_distance)
    assert "3 frames of 50 values each" in transposed and "pass demo.T" in transposed
    embeddings = np.cumsum(np.random.default_rng(1).normal(size=(20, 64)), axis=0)
    assert demo_warnings(embeddings, euclidean_distance) == []  # 20 frames of 64-d: no warning
    images = np.cumsum(np.random.default_rng(2).normal(size=(20, 12288)), axis=0)  # 64x64x3
    assert demo_warnings(images, euclidean_distance) == []  # a sample of pairs: no GBs of them
    long_walk = np.cumsum(np.random.default_rng(3).normal(size=(5000, 3)), axis=0)
    (flipped,) = demo_warnings(long_walk.T, euclidean_distance)  # its 5000 columns: sampled
    assert "3 frames of 5000 values each" in flipped
    steps = np.zeros((50, 3))
    steps[1:13, 0] = 1.0  # 12 moving steps, then 37 nearly still ones
    steps[13:, 0] = 1e-4
    (still,) = demo_warnings(np.cumsum(steps, axis=0), euclidean_distance)
    assert "holds (nearly) still for 37 of its 49 steps" in still
    diagnosis = diagnose(np.cumsum(steps, axis=0), euclidean_distance, episode_length=60)
    assert diagnosis.warnings == [still]
    from seqreward.diagnosis.output import write_diagnosis

    written = write_diagnosis(diagnosis, tmp_path)
    assert (tmp_path / "warnings.txt").read_text() == still + "\n" and written[-1].name == (
        "warnings.txt"
    )


def test_near_demo_references_are_the_true_episode_a_step_or_half_a_step_off():
    """Hand-checkable: noise whose RMS norm per frame is 0.5 and 1 demo step, an offset of
    exactly half a step; grid cells get none."""
    demo = np.stack([np.linspace(0, 1, 11), np.zeros(11)], axis=1)  # steps of 0.1 along x
    assert demo_step(demo) == pytest.approx(0.1)
    true = demo_references(demo, 200)[0]
    near = near_demo_references(true, demo_step(demo), seed=0)
    assert [r.kind for r in near] == ["near"] * 3 and {r.role for r in near} == {"neutral"}
    offsets = [np.linalg.norm(r.frames - true.frames, axis=-1) for r in near]
    # the noise's root-mean-square norm per frame is the size asked (200 frames: within 10%)
    assert np.sqrt(np.mean(offsets[0] ** 2)) == pytest.approx(0.05, rel=0.1)
    assert np.sqrt(np.mean(offsets[1] ** 2)) == pytest.approx(0.1, rel=0.1)
    np.testing.assert_allclose(offsets[2], 0.05)
    cells = Reference("true", np.zeros((1, 5, 2), dtype=np.intp), "true")
    assert near_demo_references(cells, 1.0) == []


def test_a_temperature_that_pays_only_the_exact_demo_is_flagged_and_not_recommended():
    """ORCA's coverage product at a tenth of the cost scale pays a learner half a step off the
    demo next to nothing: flagged pays-only-exact. Its margin over exact edits of the demo is
    the widest, so without the near-demo references it would be the recommendation."""
    t = np.linspace(0, 1, 20)
    demo = np.stack([np.cos(3 * t), np.sin(3 * t)], axis=1)
    kwargs = dict(episode_length=40, methods=["orca"], factors=(0.1, 3.0))
    with_near = diagnose(demo, euclidean_distance, **kwargs)
    sharp, mild = with_near.summary
    assert "pays-only-exact" in sharp["flags"] and sharp["near_share"] < 0.1
    assert "pays-only-exact" not in mild["flags"] and mild["near_share"] > 0.1
    assert with_near.recommendation is mild
    without = diagnose(demo, euclidean_distance, near=False, **kwargs)
    assert "pays-only-exact" not in without.summary[0]["flags"]
    assert without.summary[0]["near_share"] == ""


def test_margins_within_the_tie_go_to_the_reward_that_pays_near_demo_episodes_most():
    from seqreward.diagnosis.core import MARGIN_TIE, _recommend

    base = {"rank": 1, "flags": ""}
    sharp = {**base, "margin": 0.90, "near_share": 0.2}
    mild = {**base, "margin": 0.90 - MARGIN_TIE / 2, "near_share": 0.8}
    far = {**base, "margin": 0.90 - 2 * MARGIN_TIE, "near_share": 0.99}
    assert _recommend([sharp, mild, far]) is mild
    assert _recommend([sharp, far]) is sharp
    assert _recommend([{**sharp, "flags": "pays-only-exact"}]) is None


def _reacher_demo() -> np.ndarray:
    """(50, 2) fingertip positions of a scripted Reacher-v5 episode (seed 0): joint targets by
    inverse kinematics, a PD controller; it reaches the target in ~13 steps and holds."""
    gym = pytest.importorskip("gymnasium")
    env = gym.make("Reacher-v5")
    obs, _ = env.reset(seed=0)
    l1, l2 = 0.1, 0.11  # the arm's links
    x, y = obs[4:6]
    elbow = np.arccos(np.clip((x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1, 1))
    shoulder = np.arctan2(y, x) - np.arctan2(l2 * np.sin(elbow), l1 + l2 * np.cos(elbow))
    tips = []
    for _ in range(50):
        joints = np.array([np.arctan2(obs[2], obs[0]), np.arctan2(obs[3], obs[1])])
        error = (np.array([shoulder, elbow]) - joints + np.pi) % (2 * np.pi) - np.pi
        tips.append(obs[4:6] + obs[8:10])  # target + (fingertip - target)
        obs, *_ = env.step(np.clip(2.0 * error - 0.15 * obs[6:8], -1, 1))
    env.close()
    assert np.linalg.norm(obs[8:10]) < 0.01  # the demo does the task
    return np.array(tips)


def test_a_reacher_demo_that_holds_still_is_warned_about_and_trimmed_gets_usable_advice():
    """The newcomer's case (issue 45): gymnasium's Reacher with a scripted demo that holds
    still for most of its length. As it is, the cost scale collapses: the diagnosis warns, and
    its best margin is a tie with a failing reference, which the output calls weak. Trimmed as
    the warning says, the recommendation pays the near-demo references a usable share and is
    not its method's sharpest temperature."""
    from seqreward.diagnosis.core import MARGIN_TIE, NEAR_SHARE
    from seqreward.diagnosis.output import format_table
    from seqreward.distance import euclidean_distance

    demo = _reacher_demo()
    methods = ["orca", "dtw", "sdtw+", "ot"]  # the recommendations below, and a foil
    held = diagnose(demo, euclidean_distance, episode_length=50, methods=methods)
    assert any("holds (nearly) still" in w for w in held.warnings)
    assert held.recommendation["margin"] < MARGIN_TIE
    assert "weak: a margin under 0.05" in format_table(held)
    moving = np.linalg.norm(np.diff(demo, axis=0), axis=1) >= 1e-3
    trimmed = demo[np.r_[True, moving]]
    advice = diagnose(trimmed, euclidean_distance, episode_length=50, methods=methods)
    assert not advice.warnings
    best = advice.recommendation
    assert best["margin"] >= MARGIN_TIE and best["near_share"] >= NEAR_SHARE
    sharpest = min(s["factor"] for s in advice.summary if s["method"] == best["method"])
    assert best["factor"] > sharpest
    assert "weak:" not in format_table(advice)


def test_metaworlds_own_rows_are_at_the_values_its_train_command_trains_with():
    """Each reward's configured row of ``diagnose metaworld`` is at what ``seqreward train
    metaworld --reward R`` runs (the tuned defaults where no flag sets them; the CLI's parser
    and config builder here, an independent path), and a value the config sets is kept.
    Mutation tried: the configured rows left at the config's own values (ORCA at tau 0.1):
    fails the committed-audit test above."""
    import dataclasses

    from seqreward.cli import _train_config, build_parser
    from seqreward.envs.metaworld.run import (
        TUNED_REWARD_DEFAULTS,
        MetaWorldConfig,
        reward_options,
        trained_config,
    )
    from seqreward.registry import get_env

    spec = get_env("metaworld")
    config = MetaWorldConfig(task="button-press", reward="ot")
    for reward in [*TUNED_REWARD_DEFAULTS, "dtw"]:
        args = build_parser().parse_args(["train", "metaworld", "--reward", reward])
        trained = _train_config(spec, args)
        assert dataclasses.asdict(trained_config(config, reward)) == dataclasses.asdict(trained)
    assert reward_options(trained_config(config, "orca"), "orca")["tau"] == 0.3
    assert trained_config(config, "sdtw+").reward_options == {"gamma": 0.1}
    set_by_user = dataclasses.replace(config, tau_reward=0.5)
    assert trained_config(set_by_user, "orca").tau_reward == 0.5  # kept
    own = MetaWorldConfig(task="button-press", reward="sdtw+", reward_options={"gamma": 2.0})
    assert trained_config(own, "sdtw+").reward_options == {"gamma": 2.0}  # its own reward's
    assert trained_config(own, "temporal-ot").reward_options == {"eps": 0.03}  # not another's


def test_diagnose_env_refuses_flags_given_before_env_and_takes_no_reward_options(capsys):
    """`diagnose --factors 1 nav` put the demo-only diagnosis's flag where nav's command
    never read it (and `--methods orca nav` took nav for a method): refused, naming the flags
    and where they go. `diagnose nav` scores every method, each at its own options, so it has
    no --reward-options (they went to a placeholder method only)."""
    from seqreward.cli import main

    with pytest.raises(SystemExit) as printed_help:  # help before ENV is diagnose's own help
        main(["diagnose", "--help", "nav"])
    assert printed_help.value.code == 0 and "usage: seqreward diagnose" in capsys.readouterr().out
    assert main(["diagnose", "--factors", "1", "--methods", "orca", "nav"]) == 2
    err = capsys.readouterr().err
    assert "--factors, --methods given before nav" in err and "put them after nav" in err
    assert main(["diagnose", "nav", "--reward-options", "tau=1"]) == 2
    assert "has no flag --reward-options" in capsys.readouterr().err
    for env, flag in (("nav", "--learning-rate"), ("metaworld", "--steps")):  # nothing trains
        assert main(["diagnose", env, flag, "1"]) == 2
        assert f"has no flag {flag}" in capsys.readouterr().err
    for env in ("nav", "humanoid"):  # no trained-policy references: refused, not ignored
        assert main(["diagnose", env, "--policy-runs", "some/run", "--no-progress"]) == 2
        assert "scores no trained policies" in capsys.readouterr().err


def test_the_demo_command_refuses_what_its_distances_cannot_compare(tmp_path, capsys):
    """`diagnose --demo`: an (M, H, W) demo is refused with the reshape that fixes it; an
    integer demo is read as continuous frames (float64), not as nav's grid cells, which would
    drop the near-demo references; an infinite factor and a misspelt method name the flag."""
    from seqreward.cli import main
    from seqreward.experiments.diagnose import load_demo_array

    images = tmp_path / "images.npy"
    np.save(images, np.zeros((6, 4, 4)))
    assert main(["diagnose", "--demo", str(images), "--episode-length", "8"]) == 2
    assert "demo.reshape(len(demo), -1)" in capsys.readouterr().err
    counts = tmp_path / "counts.npy"
    np.save(counts, np.arange(12).reshape(6, 2))
    assert load_demo_array(counts).dtype == np.float64
    demo = tmp_path / "walk.npy"
    np.save(demo, np.cumsum(np.ones((6, 2)), axis=0))
    command = ["diagnose", "--demo", str(demo), "--episode-length", "8"]
    assert main([*command, "--factors", "inf"]) == 2
    assert "--factors must be finite positive" in capsys.readouterr().err
    assert main([*command, "--methods", "orcaa"]) == 2
    assert "did you mean 'orca'" in capsys.readouterr().err


def test_references_and_distances_of_the_wrong_shape_are_refused_by_name():
    """A reference of (T, D) frames (one episode without its batch axis), a distance that
    returns (T, M) instead of (S, T, M), and progress outside [0, 1] (frame indices passed by
    mistake) each get an error naming what is wrong, not an IndexError deep inside."""
    from seqreward.diagnosis.references import Reference, time_warp

    demo = np.cumsum(np.ones((6, 2)), axis=0)
    true = Reference("true", demo[None], "true")
    flat = Reference("flat", demo, "fails")  # (6, 2): read as 6 episodes of 2-d "frames"
    with pytest.raises(ValueError, match="reference 'flat': frames of shape \\(6, 2\\)"):
        diagnose(demo, euclidean_distance, references=[true, flat])

    def unbatched(frames, demo):
        return euclidean_distance(frames, demo)[0]

    with pytest.raises(ValueError, match="distance returned shape \\(6, 6\\)"):
        diagnose(demo, unbatched, references=[true])
    with pytest.raises(ValueError, match="progress must lie in \\[0, 1\\]"):
        time_warp(demo, np.array([0.0, 2.0, 5.0]))
    assert time_warp(demo, np.array([0.0, 0.5, 1.0]))[1].tolist() == [3.5, 3.5]


def test_a_default_temperature_is_printed_as_its_value():
    """A reward diagnosed at its method's default temperature printed ``default``; the output
    says the value a run of it would use (the CSVs keep ``default``), and only where it
    applies: not tau under a linear transform, not a temperature set to ``auto``."""
    from seqreward.diagnosis.core import RewardVariant
    from seqreward.diagnosis.output import format_table
    from seqreward.rewards.methods import METHODS

    walk = np.cumsum(np.random.default_rng(0).normal(size=(12, 2)), axis=0)
    variants = [
        RewardVariant("orca"),
        RewardVariant("dtw", {"transform": "linear", "max_cost": 100.0}),  # tau does nothing
        RewardVariant("sdtw+", {"gamma": "auto", "cost_scale": 1.0}),  # set, not a default
    ]
    diagnosis = diagnose(walk, euclidean_distance, episode_length=16, variants=variants)
    assert diagnosis.summary[0]["temperature"] == "default"
    table = format_table(diagnosis)
    line = {row.split()[0]: row for row in table.splitlines()[1:4]}
    assert f"tau={METHODS['orca'].options['tau']:.3g} (default)" in line["orca"]
    assert "(default)" not in line["dtw"] and "(default)" not in line["sdtw+"]
    assert "gamma=auto" in line["sdtw+"]


def test_every_option_of_a_grid_row_is_printed():
    """SDTW+'s grid rows vary gamma and hold its exp tau at the auto factor x the cost scale:
    the printed table shows both, so a user can rerun the row exactly (the issue's reader saw
    only gamma)."""
    from seqreward.diagnosis.core import AUTO_FACTORS, temperature_grid
    from seqreward.diagnosis.output import format_table

    walk = np.cumsum(np.random.default_rng(1).normal(size=(12, 2)), axis=0)
    scale = 2.0
    variants = temperature_grid(["sdtw+"], scale, factors=(0.1, 1.0))
    diagnosis = diagnose(walk, euclidean_distance, episode_length=16, variants=variants)
    lines = [row for row in format_table(diagnosis).splitlines() if row.startswith("sdtw+")]
    assert len(lines) == 2
    tau = f"tau={AUTO_FACTORS['tau'] * scale:.3g}"
    for factor in (0.1, 1.0):
        gamma = f"gamma={factor * scale:.3g}"
        assert [line for line in lines if gamma in line and tau in line], (gamma, tau, lines)
