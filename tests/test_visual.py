"""Visual encoder: backbones, dataset collection, uncertainty (eq. 4), visual distance (eq. 5)."""

from __future__ import annotations

import csv
import dataclasses
import json
import zlib

import numpy as np
import pytest
import torch

from seqreward.distance import encoding_confidence, pose_distance, uncertainty, visual_distance
from seqreward.distance.pose import ARM_GEOMS
from seqreward.distance.visual import split_encoding
from seqreward.envs.humanoid.collect import FALLEN_HEIGHT, CollectConfig, collect, kept_steps
from seqreward.evaluation.statistics import bootstrap_mean_ci
from seqreward.visual.backbones import build_backbone, load_pretrained
from seqreward.visual.dataset import SPLITS, load_dataset
from seqreward.visual.encoder import VisualEncoder
from seqreward.visual.train import (
    EncoderTrainConfig,
    auroc,
    depth_and_image_plane_error_cm,
    evaluate_encoder,
    geom_error_cm,
    train_encoder,
)

# -- backbones --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "params_with_fc", "fc_params"),
    # torchvision's published parameter counts; the 1000-class fc is 512*1000+1000 / 2048*1000+1000
    [("resnet18", 11_689_512, 513_000), ("resnet50", 25_557_032, 2_049_000)],
)
def test_resnet_matches_torchvision_parameter_count_and_names(name, params_with_fc, fc_params):
    backbone = build_backbone(name)
    assert sum(p.numel() for p in backbone.parameters()) == params_with_fc - fc_params
    keys = set(backbone.state_dict())
    assert {"conv1.weight", "bn1.running_mean", "layer1.0.conv1.weight"} <= keys
    assert "layer2.0.downsample.0.weight" in keys and "layer2.0.downsample.1.running_var" in keys
    if name == "resnet50":
        assert "layer4.2.bn3.weight" in keys and "layer3.5.conv3.weight" in keys
    out = backbone.eval()(torch.zeros(2, 3, 64, 64))
    assert out.shape == (2, backbone.feature_dim)


def test_spatial_softmax_reads_where_each_channel_fires():
    from seqreward.visual.backbones import SpatialSoftmax

    layer = SpatialSoftmax(5, 9)
    maps = torch.full((2, 3, 5, 9), -1e4)
    for n, c, row, col in [(0, 0, 0, 0), (0, 1, 4, 8), (0, 2, 2, 4), (1, 0, 1, 6), (1, 1, 3, 2)]:
        maps[n, c, row, col] = 0.0  # a one-hot map: the expectation is that cell's coordinate
    maps[1, 2] = 0.0  # a flat map: the mean of the grid, the centre
    xy = layer(maps).view(2, 3, 2)
    expected = [
        [[-1, -1], [1, 1], [0, 0]],
        [[0.5, -0.5], [-0.5, 0.5], [0, 0]],  # col 6 of 9 -> x = 0.5; row 1 of 5 -> y = -0.5
    ]
    torch.testing.assert_close(xy, torch.tensor(expected, dtype=torch.float32), atol=1e-6, rtol=0)


def test_keypoint_cnn_features_keep_position_and_appearance():
    backbone = build_backbone("cnn-keypoints").eval()
    with torch.no_grad():  # a sharp softmax, as training makes it: an untrained one is near flat
        backbone.keypoints.log_temperature.fill_(-6.0)
    image = torch.zeros(1, 3, 64, 64)
    left, right = image.clone(), image.clone()
    left[..., 20:28, 4:12] = 3.0
    right[..., 20:28, 52:60] = 3.0
    with torch.no_grad():
        f_left, f_right = backbone(torch.cat([left, right]))
    assert f_left.shape == (backbone.feature_dim,)
    keypoints = 2 * 64  # (x, y) per channel of the 64-channel map, first in the features
    x_left, x_right = f_left[:keypoints:2], f_right[:keypoints:2]
    # a bright patch moved from the left edge to the right edge moves the mean keypoint right
    assert (x_right - x_left).mean() > 0.2
    with pytest.raises(ValueError, match="multiple of 16"):
        build_backbone("cnn-keypoints", 40)


def test_load_pretrained_accepts_a_classifier_checkpoint_and_rejects_others(tmp_path):
    source = build_backbone("resnet18")
    state = {
        f"module.{k}": torch.randn_like(v.float()).to(v.dtype)
        for k, v in source.state_dict().items()
    }
    state["module.fc.weight"] = torch.zeros(1000, 512)
    state["module.fc.bias"] = torch.zeros(1000)
    torch.save(state, tmp_path / "ckpt.pt")
    target = build_backbone("resnet18")
    load_pretrained(target, tmp_path / "ckpt.pt")
    assert torch.equal(
        target.state_dict()["layer3.1.conv2.weight"], state["module.layer3.1.conv2.weight"]
    )
    with pytest.raises(ValueError, match="does not match"):
        load_pretrained(build_backbone("resnet50"), tmp_path / "ckpt.pt")


# -- uncertainty and distance -----------------------------------------------------------------


def test_uncertainty_is_equation_4():
    mean, std, k, eps = 1.0, 0.5, 2.0, 1.0
    loss = np.array([0.2, 1.0, 3.0, 100.0])
    expected = [eps, 1 - np.exp(0.0) + eps, 1 - np.exp(-4.0 / (2 * 1.0**2)) + eps, 1 + eps]
    np.testing.assert_allclose(uncertainty(loss, mean, std, k, eps), expected, atol=1e-12)


def test_visual_distance_is_equation_5():
    rng = np.random.default_rng(0)
    learner = rng.normal(size=(2, 4, 55))
    demo = rng.normal(size=(3, 55))
    learner[..., 54] = rng.uniform(1, 2, (2, 4))
    demo[:, 54] = rng.uniform(1, 2, 3)
    joints_l = learner[..., :54].reshape(2, 4, 18, 3)
    joints_d = demo[:, :54].reshape(3, 18, 3)
    plain = visual_distance(learner, demo, scale=False)
    np.testing.assert_allclose(plain, pose_distance(joints_l, joints_d))
    scaled = visual_distance(learner, demo)
    b, t, m = 1, 2, 0
    hand = learner[b, t, 54] * demo[m, 54] * np.linalg.norm(joints_l[b, t, 12:] - joints_d[m, 12:])
    assert scaled[b, t, m] == pytest.approx(hand)
    np.testing.assert_allclose(encoding_confidence(learner), 2.0 - learner[..., 54])
    with pytest.raises(ValueError, match="55"):
        visual_distance(learner[..., :54], demo)


def test_auroc_matches_pair_counting():
    rng = np.random.default_rng(1)
    neg = rng.integers(0, 5, 40).astype(float)
    pos = rng.integers(2, 8, 30).astype(float)
    pairs = (pos[:, None] > neg[None]).mean() + 0.5 * (pos[:, None] == neg[None]).mean()
    assert auroc(neg, pos) == pytest.approx(pairs)
    assert auroc([0, 1], [2, 3]) == 1.0


# -- dataset ----------------------------------------------------------------------------------


def test_kept_steps_follow_the_paper_rule():
    rng = np.random.default_rng(0)
    assert kept_steps(rng, 120, 5, 0.0) == list(range(20, 120, 5))
    always = kept_steps(rng, 120, 5, 1.0)
    assert len(always) == 24 and all(5 * i <= s < 5 * i + 5 for i, s in enumerate(always[:4]))
    kept_first = [len(kept_steps(rng, 120, 5, 0.25)) - 20 for _ in range(2000)]
    assert np.mean(kept_first) / 4 == pytest.approx(0.25, abs=0.03)


TINY = CollectConfig(
    samples=90,
    size=48,
    cameras=("front",),
    rollouts_per_shard=1,
    seed=3,
    val_fraction=0.3,
    test_fraction=0.2,
)


@pytest.fixture(scope="module")
def tiny_dataset(tmp_path_factory):
    out = tmp_path_factory.mktemp("poses")
    collect(TINY, out, progress=False)
    return out


def test_collect_is_deterministic_and_resumes(tiny_dataset, tmp_path):
    manifest = json.loads((tiny_dataset / "manifest.json").read_text())
    assert manifest["complete"] and manifest["samples"] >= TINY.samples
    again = tmp_path / "again"
    collect(TINY, again, progress=False)
    (again / manifest["shards"][1]["file"]).unlink()  # a crash lost one shard
    resumed = collect(TINY, again, progress=False)
    assert [s["sha256"] for s in resumed["shards"]] == [s["sha256"] for s in manifest["shards"]]
    with pytest.raises(ValueError, match="different config"):
        collect(dataclasses.replace(TINY, seed=5), again)


def test_dataset_labels_are_the_rendered_pose(tiny_dataset):
    from seqreward.envs.humanoid.env import HumanoidSequenceEnv

    data = load_dataset(tiny_dataset)
    assert data["images"].shape[1:] == (48, 48, 3) and data["geom_xpos"].shape[1:] == (18, 3)
    fallen = data["split"] == SPLITS.index("fallen")
    np.testing.assert_array_equal(fallen, data["torso_height"] < FALLEN_HEIGHT)
    env = HumanoidSequenceEnv(render_mode="rgb_array", width=48, height=48)
    env.reset(seed=0)
    for i in [0, len(data["qpos"]) // 2, len(data["qpos"]) - 1]:
        env.set_pose(data["qpos"][i].astype(np.float64))
        np.testing.assert_allclose(env.geom_positions(), data["geom_xpos"][i], atol=1e-4)
    env.close()
    test_rollouts = set(data["rollout"][data["split"] == SPLITS.index("test")])
    train_rollouts = set(data["rollout"][data["split"] == SPLITS.index("train")])
    assert not test_rollouts & train_rollouts  # held out by rollout, not by frame


def test_load_dataset_checks_hashes(tiny_dataset, tmp_path):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(tiny_dataset, copy)
    shard = sorted(copy.glob("shard-*.npz"))[0]
    shard.write_bytes(shard.read_bytes()[:-10] + b"0123456789")
    with pytest.raises(ValueError, match="hash"):
        load_dataset(copy)
    with pytest.raises(ValueError, match="collect"):
        load_dataset(tmp_path / "missing")


# -- training ---------------------------------------------------------------------------------


def test_train_save_load_and_statistics(tiny_dataset, tmp_path):
    config = EncoderTrainConfig(
        data=str(tiny_dataset), input_size=32, epochs=2, ae_epochs=2, batch_size=8, threads=1
    )
    summary = train_encoder(config, tmp_path / "enc", progress=False)
    rows = list(csv.DictReader((tmp_path / "enc" / "metrics.csv").open()))
    joints = [r for r in rows if r["stage"] == "joints"]
    best_row = min(joints, key=lambda r: float(r["val_error_cm"]))  # first minimum wins ties
    assert summary["best_epoch"] == int(best_row["epoch"])
    encoder = VisualEncoder.load(tmp_path / "enc", bf16=False)
    # the saved model is that epoch's backbone: its validation error, recomputed from the frames
    val = load_dataset(tiny_dataset, ("val",))
    val_pred, _ = split_encoding(encoder.encode(val["images"]))
    assert geom_error_cm(val_pred, val["geom_xpos"]) == pytest.approx(
        float(best_row["val_error_cm"]), abs=2e-3
    )
    train = load_dataset(tiny_dataset, ("train",))
    losses = encoder.reconstruction_loss(train["images"])
    assert encoder.spec.recon_mean == pytest.approx(losses.mean(), rel=1e-4)
    assert encoder.spec.recon_std == pytest.approx(losses.std(), rel=1e-3)
    batch = train["images"][:6].reshape(2, 3, 48, 48, 3)
    encoded = encoder.encode(batch)
    assert encoded.shape == (2, 3, 55)
    u = uncertainty(losses[:6], encoder.spec.recon_mean, encoder.spec.recon_std)
    np.testing.assert_allclose(encoded.reshape(6, 55)[:, 54], u, rtol=1e-4)  # batched float32
    rows = (tmp_path / "enc" / "metrics.csv").read_text().splitlines()
    assert len(rows) == 1 + 4
    # rerunning the same command resumes from the finished checkpoint: nothing is retrained
    again = train_encoder(config, tmp_path / "enc", progress=False)
    assert again["val_error_cm"] == summary["val_error_cm"]
    assert len((tmp_path / "enc" / "metrics.csv").read_text().splitlines()) == 5
    with pytest.raises(ValueError, match="uint8"):
        encoder.encode(batch.astype(np.float32))
    result = evaluate_encoder(encoder, tiny_dataset)  # TINY has test and fallen frames
    test = load_dataset(tiny_dataset, ("test",))
    assert result["test_rollouts"] == len(set(test["rollout"])) > 1
    pred, _ = split_encoding(encoder.encode(test["images"]))
    per_geom = 100.0 * np.linalg.norm(pred - test["geom_xpos"], axis=-1)
    for key, errors in (
        ("mean_geom_error_cm", per_geom.mean(axis=1)),
        ("mean_arm_error_cm", per_geom[:, ARM_GEOMS].mean(axis=1)),
    ):
        assert result[key] == pytest.approx(errors.mean(), abs=1e-3)
        # the CI resamples whole test rollouts: against a hand-written cluster bootstrap, the
        # reported bounds sit between its 0.5-5% and 95-99.5% quantiles
        quantiles = cluster_bootstrap_quantiles(errors, test["rollout"], (0.5, 5, 95, 99.5))
        low, high = result[f"{key}_ci"]
        assert quantiles[0] - 1e-3 <= low <= quantiles[1] + 1e-3, (key, low, quantiles)
        assert quantiles[2] - 1e-3 <= high <= quantiles[3] + 1e-3, (key, high, quantiles)
        frame_low, frame_high = bootstrap_mean_ci(errors)  # resampling frames is too narrow:
        assert frame_low > quantiles[1] or frame_high < quantiles[2]  # the check tells them apart


def cluster_bootstrap_quantiles(
    values: np.ndarray, groups: np.ndarray, percents, reps: int = 20_000
) -> np.ndarray:
    """Percentiles of the mean of ``values`` over resamples of whole groups, written as the
    procedure reads: draw as many groups as there are, with replacement, pool their values."""
    rng = np.random.default_rng(99)
    members = [values[groups == g] for g in np.unique(groups)]
    means = np.empty(reps)
    for r in range(reps):
        drawn = rng.integers(0, len(members), len(members))
        means[r] = np.concatenate([members[g] for g in drawn]).mean()
    return np.percentile(means, percents)


def test_geom_error_is_mean_euclidean_in_cm():
    true = np.zeros((2, 18, 3))
    pred = np.zeros((2, 18, 3))
    pred[0, :, 0] = 0.03  # 3 cm off on every geom of the first frame
    assert geom_error_cm(pred, true) == pytest.approx(1.5)


def test_error_splits_into_the_cameras_depth_and_its_image_plane():
    from seqreward.visual.rendering import camera_forward

    forward = camera_forward()
    # azimuth 180, elevation -10: the camera looks along -x, tilted down by 10 degrees
    np.testing.assert_allclose(
        forward, [-np.cos(np.radians(10)), 0, -np.sin(np.radians(10))], atol=1e-12
    )
    true = np.zeros((2, 18, 3))
    pred = true + 0.04 * forward  # 4 cm along the line of sight on every geom
    pred[1] += [0.0, 0.03, 0.0]  # and 3 cm sideways on the second frame
    depth, image_plane = depth_and_image_plane_error_cm(pred, true, forward)
    assert depth == pytest.approx(4.0) and image_plane == pytest.approx(1.5)
    assert depth_and_image_plane_error_cm(pred, true, forward, slice(12, 18))[1] == pytest.approx(
        1.5
    )


def test_oracle_takes_one_part_of_the_error_out_of_the_encodings():
    from seqreward.envs.humanoid.fidelity import without_error_part
    from seqreward.visual.rendering import camera_forward

    forward = camera_forward()
    rng = np.random.default_rng(0)
    true = rng.normal(size=(2, 5, 18, 3))
    side = np.cross(forward, [0.0, 0.0, 1.0])  # in the image plane
    pred = true + 0.04 * forward + 0.03 * side / np.linalg.norm(side)
    encodings = np.concatenate([pred.reshape(2, 5, 54), np.full((2, 5, 1), 1.3)], axis=-1)
    no_depth = without_error_part(encodings, true, "depth")
    no_plane = without_error_part(encodings, true, "image-plane")
    assert no_depth.shape == encodings.shape and (no_depth[..., 54] == np.float32(1.3)).all()
    error = no_depth[..., :54].reshape(2, 5, 18, 3) - true
    np.testing.assert_allclose(np.linalg.norm(error, axis=-1), 0.03, atol=1e-5)
    np.testing.assert_allclose(error @ forward, 0.0, atol=1e-5)
    error = no_plane[..., :54].reshape(2, 5, 18, 3) - true
    np.testing.assert_allclose(error, np.broadcast_to(0.04 * forward, error.shape), atol=1e-5)
    with pytest.raises(ValueError, match="oracle"):
        without_error_part(encodings, true, "width")


# -- rewards from encodings -------------------------------------------------------------------


def test_sequence_reward_featurize_and_step_weight():
    from seqreward import sequence_reward
    from seqreward.integration import SequenceReward

    rng = np.random.default_rng(2)
    demo = rng.normal(size=(4, 2))
    frames = rng.normal(size=(3, 6, 2))

    def distance(a, b):
        return np.linalg.norm(a[..., :, None, :] - b[None], axis=-1)

    weight = rng.uniform(0.2, 1.0, (3, 6))
    reward = SequenceReward(
        demo, distance, "sdtw+", featurize=lambda x: 2 * x, step_weight=lambda x: weight
    )
    expected = sequence_reward(distance(2 * frames, demo), "sdtw+") * weight
    np.testing.assert_allclose(reward(frames), expected)


def test_video_similarity_reward_is_a_final_cosine():
    from seqreward.rewards.video import VideoSimilarityReward

    def embed(videos):  # mean pixel colour per video: (B, T, H, W, 3) -> (B, 3)
        return videos.reshape(len(videos), -1, 3).mean(axis=1)

    demo = np.zeros((5, 2, 2, 3), np.uint8)
    demo[..., 0] = 200  # red demo
    learner = np.zeros((2, 7, 2, 2, 3), np.uint8)
    learner[0, ..., 0] = 50  # red, darker: same direction
    learner[1, ..., 0] = 100
    learner[1, ..., 1] = 100  # yellow: 45 degrees away
    rewards = VideoSimilarityReward(demo, embed, scale=2.0)(learner)
    assert rewards.shape == (2, 7) and not rewards[:, :-1].any()
    np.testing.assert_allclose(rewards[:, -1], [2.0, 2.0 / np.sqrt(2)])


def test_env_frame_in_info_is_the_render():
    from seqreward.envs.humanoid.env import HumanoidSequenceEnv

    env = HumanoidSequenceEnv(render_mode="rgb_array", width=40, height=40, frame_in_info=True)
    env.reset(seed=0)
    _, _, _, _, info = env.step(env.action_space.sample())
    assert info["frame"].shape == (40, 40, 3)
    np.testing.assert_array_equal(info["frame"], env.render())
    env.close()
    with pytest.raises(ValueError, match="rgb_array"):
        HumanoidSequenceEnv(frame_in_info=True)


@pytest.mark.parametrize(("name", "arm_cm"), [(None, 3.0), ("front", 6.0)])
def test_shipped_encoder_reads_the_shipped_demonstrations(name, arm_cm):
    from seqreward.envs.humanoid.demos import load_demo_frames, load_demo_geoms
    from seqreward.visual.rendering import RenderSpec

    fp32 = VisualEncoder.load(name, bf16=False)
    bf16 = VisualEncoder.load(name, bf16=True)
    # the default encoder reads the default RenderSpec's frames (the shipped demos' render)
    assert (fp32.spec.render_spec() == RenderSpec()) == (name is None)
    for task in ("left-arm-up", "both-arms-down"):
        frames = load_demo_frames(task, fp32.spec.render_spec())
        encoded = fp32.encode(frames)
        joints = encoded[:, :54].reshape(-1, 18, 3)
        # the demo's true geom positions are the independent truth; when shipped, the arms
        # were off by 1.3-1.6 cm (default, front+top) and 2.2-3.4 cm (front)
        assert geom_error_cm(joints, load_demo_geoms(task), slice(12, 18)) < arm_cm
        assert (encoded[:, 54] < 1.05).all()  # in distribution: u close to epsilon
        fast = bf16.encode(frames)
        assert np.abs(fast[:, :54] - encoded[:, :54]).max() < 0.01  # bf16 within 1 cm
        assert np.abs(fast[:, 54] - encoded[:, 54]).max() < 0.02


# -- render path and training levers ----------------------------------------------------------


def test_narrowed_view_renders_the_centre_crop():
    """A camera with ``view`` 0.75 at 96 px sees what the central 96 pixels of the full 128-px
    view see (pinhole geometry: the pixel centres coincide)."""
    from seqreward.envs.humanoid.env import HumanoidSequenceEnv

    frames = {}
    for size, view in ((128, 1.0), (96, 0.75)):
        env = HumanoidSequenceEnv(render_mode="rgb_array", width=size, height=size, view=view)
        env.reset(seed=0)
        frames[view] = env.render().astype(int)
        env.close()
    centre = frames[1.0][16:112, 16:112]
    assert np.abs(frames[0.75] - centre).mean() < 2.0  # rasterisation differs at edges only
    assert np.abs(frames[0.75] - frames[1.0][:96, :96]).mean() > 10.0  # and not any crop


def test_fast_scene_drops_the_reflection_and_skybox():
    from seqreward.envs.humanoid.env import HumanoidSequenceEnv
    from seqreward.visual.rendering import RenderSpec

    images = {}
    for scene in ("fast", "reflective"):
        env = HumanoidSequenceEnv(
            render_mode="rgb_array", **RenderSpec(48, 1.0, scene, ("front",)).env_kwargs()
        )
        env.reset(seed=0)
        images[scene] = env.render()
        env.close()
    assert (images["fast"][:4] == 0).all()  # no skybox: the sky is the black clear colour
    assert images["reflective"][:4].mean() > 20
    with pytest.raises(ValueError, match="scene"):
        RenderSpec(64, 1.0, "glossy")


def test_fast_scene_floor_is_one_quad_and_looks_like_the_grid(monkeypatch):
    """The fast scene draws the floor as one quad instead of MuJoCo's 0.125 m grid (~100k quads):
    the frames match the grid floor's within 1/255, and the env's physics model is untouched."""
    import mujoco

    from seqreward.envs.humanoid import env as humanoid
    from seqreward.envs.humanoid.env import FrameRenderer, HumanoidSequenceEnv

    env = HumanoidSequenceEnv()
    model, data = env.unwrapped.model, env.unwrapped.data
    sizes = model.geom_size.copy()
    cameras = ("front", "top")  # the top camera sees the floor head-on
    one_quad = FrameRenderer(model, 48, 48, 0.75, "fast", cameras)
    np.testing.assert_array_equal(model.geom_size, sizes)
    assert one_quad.model.geom_size[0, 2] == 40.0  # the 20 x 20 m half-size floor, one quad

    make = humanoid._render_model

    def grid_floor(*args):
        render_model = make(*args)
        render_model.geom_size[0, 2] = sizes[0, 2]
        return render_model

    monkeypatch.setattr(humanoid, "_render_model", grid_floor)
    grid = FrameRenderer(model, 48, 48, 0.75, "fast", cameras)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    diffs = []
    for _ in range(40):  # a staggering, falling body: the floor fills more of the frame
        env.step(rng.uniform(-0.4, 0.4, env.action_space.shape))
        mujoco.mj_forward(model, data)
        diffs.append(np.abs(one_quad.render(data).astype(int) - grid.render(data)))
    assert np.max(diffs) <= 1 and np.mean(np.array(diffs) > 0) < 0.01
    env.close()


def test_random_shift_is_a_crop_of_the_padded_image():
    from seqreward.visual.train import random_shift

    x = torch.arange(2 * 1 * 5 * 5, dtype=torch.float32).view(2, 1, 5, 5)
    assert random_shift(x, 0) is x
    shifted = random_shift(x, 2, torch.Generator().manual_seed(0))
    padded = np.pad(x.numpy(), ((0, 0), (0, 0), (2, 2), (2, 2)), mode="edge")
    for i in range(2):
        crops = [padded[i, :, dy : dy + 5, dx : dx + 5] for dy in range(5) for dx in range(5)]
        assert any(np.array_equal(shifted[i].numpy(), c) for c in crops)


def test_arm_weights_give_arms_their_share_of_the_loss():
    from seqreward.visual.train import output_weights

    w = output_weights(4.0).view(18, 3)
    assert w.mean().item() == pytest.approx(1.0)
    assert (w[12:] / w[0, 0]).allclose(torch.tensor(4.0)) and (w[:12] == w[0, 0]).all()
    assert (output_weights(1.0) == 1).all()


def test_posture_rollouts_crouch_and_stand_on_the_floor():
    import mujoco

    from seqreward.envs.humanoid.collect import KINDS, collect_shard
    from seqreward.envs.humanoid.env import HumanoidSequenceEnv

    config = CollectConfig(samples=1, size=32, rollouts_per_shard=6, kind_weights=(0, 0, 0, 1))
    shard = collect_shard(config, 0)
    assert (shard["kind"] == KINDS.index("posture")).all()
    env = HumanoidSequenceEnv()
    env.reset(seed=0)
    lowest = []
    for qpos in shard["qpos"][::7]:
        env.set_pose(qpos.astype(np.float64))
        # lowest body point, computed independently from mesh-free geometry: spheres and
        # capsule end caps (the end points are centre +- half-length along the local z axis)
        z = []
        for g in range(1, env.model.ngeom):
            centre, radius = env.data.geom_xpos[g], env.model.geom_size[g, 0]
            if env.model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE:
                axis = env.data.geom_xmat[g].reshape(3, 3)[:, 2] * env.model.geom_size[g, 1]
                z += [centre[2] + axis[2] - radius, centre[2] - axis[2] - radius]
            else:
                z.append(centre[2] - radius)
        lowest.append(min(z))
    env.close()
    assert np.all(np.array(lowest) > -1e-3) and np.all(np.array(lowest) < 0.021)
    assert shard["torso_height"].min() < 1.15  # crouched or kneeling, not just standing


# -- several views per frame ------------------------------------------------------------------


def test_a_frame_holds_its_views_side_by_side():
    from seqreward.envs.humanoid.env import HumanoidSequenceEnv
    from seqreward.visual.rendering import RenderSpec

    def render(cameras, qpos=None):
        env = HumanoidSequenceEnv(
            **RenderSpec(40, 0.75, "fast", cameras).env_kwargs(), render_mode="rgb_array"
        )
        env.reset(seed=0)
        if qpos is not None:
            env.set_pose(qpos)
        frame = env.render()
        env.close()
        return frame

    both, front, top = render("front+top"), render(("front",)), render(("top",))
    assert both.shape == (40, 80, 3) and front.shape == top.shape == (40, 40, 3)
    np.testing.assert_array_equal(both[:, :40], front)
    np.testing.assert_array_equal(both[:, 40:], top)
    # swinging the left arm forward (shoulder1 and 2 moved together) shows in the top view
    env = HumanoidSequenceEnv()
    env.reset(seed=0)
    qpos = env.init_qpos.copy()
    qpos[21:23] -= 0.4
    env.close()
    swung = render(("top",), qpos)
    assert np.abs(swung.astype(int) - top).mean() > 1.0
    for bad in ("front+side", ("front", "front"), ""):
        with pytest.raises(ValueError, match="cameras"):
            RenderSpec(40, 0.75, "fast", bad)


def test_camera_axes_by_hand():
    from seqreward.visual.rendering import camera_forward

    # the release's camera: azimuth 180 (looking back along -x at the humanoid), 10 deg down
    down = np.radians(10.0)
    np.testing.assert_allclose(camera_forward(), [-np.cos(down), 0.0, -np.sin(down)], atol=1e-12)
    np.testing.assert_allclose(camera_forward("top"), [0.0, 0.0, -1.0], atol=1e-12)
    # the top camera's image plane holds the front camera's depth axis
    assert abs(camera_forward("top") @ camera_forward()) < 0.2
    from seqreward.envs.humanoid.env import FrameRenderer, HumanoidSequenceEnv

    env = HumanoidSequenceEnv()
    env.reset(seed=0)
    top = FrameRenderer(env.model, 32, 32, 0.75, "fast", ("top",))
    top.renderer.update_scene(env.data, top.camera)
    scene_camera = top.renderer.scene.camera[0]  # MuJoCo's own view of the camera
    np.testing.assert_allclose(scene_camera.forward, camera_forward("top"), atol=1e-6)
    np.testing.assert_allclose(scene_camera.up, [-1.0, 0.0, 0.0], atol=1e-6)  # forward is down
    env.close()


def test_encoder_reads_each_view_through_the_backbone():
    from seqreward.visual.encoder import EncoderSpec, JointPredictor

    torch.manual_seed(0)
    spec = EncoderSpec(input_size=32, crop=0.75, frame_size=48, view=0.75, cameras=("front", "top"))
    model = JointPredictor(spec).eval()
    single = JointPredictor(dataclasses.replace(spec, cameras=("front",))).eval()
    single.backbone = model.backbone  # the views share one backbone
    frames = torch.randint(0, 256, (3, 48, 96, 3), dtype=torch.uint8)
    x = model.preprocess(frames)
    assert x.shape == (3, 6, 32, 32)
    left, right = frames[:, :, :48].contiguous(), frames[:, :, 48:].contiguous()
    torch.testing.assert_close(x[:, :3], single.preprocess(left))
    torch.testing.assert_close(x[:, 3:], single.preprocess(right))
    with torch.no_grad():
        by_hand = torch.cat([single.features(left), single.features(right)], dim=1)
        torch.testing.assert_close(model.features(frames), by_hand, rtol=1e-4, atol=1e-5)
    assert model.head[0].in_features == 2 * single.head[0].in_features
    with pytest.raises(ValueError, match="front\\+top"):
        model.preprocess(frames[:, :, :95])


def test_two_view_dataset_holds_the_same_poses_and_trains(tiny_dataset, tmp_path):
    two = dataclasses.replace(TINY, cameras="front+top")
    assert two.cameras == ("front", "top")
    collect(two, tmp_path / "two", progress=False)
    one, both = load_dataset(tiny_dataset), load_dataset(tmp_path / "two")
    np.testing.assert_array_equal(one["geom_xpos"], both["geom_xpos"])  # rendering draws no RNG
    np.testing.assert_array_equal(one["images"], both["images"][:, :, :48])
    config = EncoderTrainConfig(
        data=str(tmp_path / "two"), input_size=32, epochs=1, ae_epochs=1, batch_size=8, threads=1
    )
    train_encoder(config, tmp_path / "enc", progress=False)
    encoder = VisualEncoder.load(tmp_path / "enc", bf16=False)
    assert encoder.spec.cameras == ("front", "top")
    assert encoder.spec.render_spec() == two.render_spec()
    assert encoder.encode(both["images"][:5]).shape == (5, 55)
    # a dataset collected before cameras were recorded resumes as a front-camera one
    manifest = json.loads((tiny_dataset / "manifest.json").read_text())
    del manifest["config"]["cameras"]
    old = tmp_path / "old"
    old.mkdir()
    for shard in manifest["shards"]:
        (old / shard["file"]).write_bytes((tiny_dataset / shard["file"]).read_bytes())
    (old / "manifest.json").write_text(json.dumps(manifest))
    assert collect(TINY, old, progress=False)["complete"]


def test_two_view_demo_round_trips(tmp_path):
    from seqreward.envs.humanoid.demos import load_demo_frames, stored_render, write_demo
    from seqreward.visual.rendering import RenderSpec

    render = RenderSpec(32, 0.75, "fast", ("front", "top"))
    write_demo("left-arm-out", tmp_path, render=render)
    assert stored_render(tmp_path) == render
    frames = load_demo_frames(tmp_path, render)
    assert frames.shape == (10, 32, 64, 3)
    np.testing.assert_array_equal(frames, load_demo_frames("left-arm-out", render))


def test_shipped_encoders_by_name_and_a_local_directory_wins(tmp_path, monkeypatch):
    from seqreward.visual.encoder import (
        DEFAULT_ENCODER,
        SHIPPED_ENCODERS,
        encoder_dir,
        is_shipped,
        load_spec,
    )

    assert is_shipped(None) and DEFAULT_ENCODER in SHIPPED_ENCODERS
    assert load_spec("front").cameras == ("front",)
    assert load_spec(None).cameras == load_spec("front+top").cameras == ("front", "top")
    monkeypatch.chdir(tmp_path)
    (tmp_path / "front").mkdir()  # a model directory named like a shipped encoder is the user's
    assert not is_shipped("front")
    with pytest.raises(ValueError, match=r"no encoder\.json"):
        encoder_dir("front")
    with pytest.raises(ValueError, match="shipped encoder"):
        encoder_dir(tmp_path / "elsewhere")


class LookupEncoder:
    """An encoder that knows the true geom positions of every frame it will be shown (looked up
    by the frame's bytes), with u = 1; ``depth_error`` adds a per-frame error along the front
    camera's line of sight, the part a frame cannot show."""

    def __init__(self, render, frames, geoms, depth_error: float = 0.0):
        from types import SimpleNamespace

        from seqreward.visual.rendering import camera_forward

        self.spec = SimpleNamespace(render_spec=lambda: render)
        self.table = {f.tobytes(): g for f, g in zip(frames, geoms, strict=True)}
        self.forward, self.depth_error = camera_forward(), depth_error

    def encode(self, images: np.ndarray) -> np.ndarray:
        flat = images.reshape(-1, *images.shape[-3:])
        codes = np.empty((len(flat), 55), np.float32)
        for i, frame in enumerate(flat):
            key = frame.tobytes()
            shift = self.depth_error * (zlib.crc32(key) / 2**32 - 0.5)  # fixed per frame
            codes[i, :54] = (self.table[key] + shift * self.forward).ravel()
            codes[i, 54] = 1.0
        return codes.reshape(*images.shape[:-3], 55)


def test_reward_fidelity_is_one_for_a_perfect_encoder_and_the_depth_oracle_restores_it(tmp_path):
    """By construction: predicted positions equal to the true ones (u = 1) make the visual
    distance the state distance, so every rollout's visual and state reward sequences are
    equal and their Spearman correlation is 1. An encoder wrong only in depth falls below 1,
    and ``oracle="depth"`` takes exactly that error out: 1 again; ``image-plane`` does not."""
    from seqreward.envs.humanoid.demos import load_demo_frames, load_demo_geoms
    from seqreward.envs.humanoid.fidelity import heldout_rollouts, reward_fidelity
    from seqreward.visual.rendering import RenderSpec

    render = RenderSpec(size=32, cameras=("front",))
    task, seed = "left-arm-up", 777
    data = heldout_rollouts(2, render, seed)
    assert data["images"].shape == (2, 120, 32, 32, 3)
    assert data["geom_xpos"].shape == (2, 120, 18, 3)
    again = heldout_rollouts(2, render, seed)
    np.testing.assert_array_equal(again["geom_xpos"], data["geom_xpos"])  # seeded
    frames = np.concatenate([data["images"].reshape(-1, 32, 32, 3), load_demo_frames(task, render)])
    geoms = np.concatenate([data["geom_xpos"].reshape(-1, 18, 3), load_demo_geoms(task)])

    def rhos(encoder, oracle=None):
        out = tmp_path / f"{encoder.depth_error}-{oracle}"
        reward_fidelity(encoder, out, [task], 2, ("sdtw+",), seed=seed, oracle=oracle)
        rows = list(csv.DictReader((out / "fidelity.csv").open()))
        return np.array(
            [float(r[f"spearman_sdtw+_{v}"]) for r in rows for v in ("none", "distance")]
        )

    np.testing.assert_allclose(rhos(LookupEncoder(render, frames, geoms)), 1.0)
    wrong_in_depth = LookupEncoder(render, frames, geoms, depth_error=0.3)
    assert rhos(wrong_in_depth).min() < 0.99
    np.testing.assert_allclose(rhos(wrong_in_depth, "depth"), 1.0)
    assert rhos(wrong_in_depth, "image-plane").min() < 0.99
