"""The policy grid: every tile is its own GIF, frame for frame, in its place."""

from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from seqreward.envs.humanoid.run import HumanoidConfig
from seqreward.errors import UsageError
from seqreward.experiments.media import LABEL_HEIGHT, gif_grid, policy_grid
from test_report import fake_run

RED, GREEN, BLUE = (255, 0, 0), (0, 255, 0), (0, 0, 255)


def solid_gif(path: Path, colors, side: int = 16) -> Path:
    """A GIF whose frame t is one solid colour, ``colors[t]``."""
    frames = np.stack([np.full((side, side, 3), c, np.uint8) for c in colors])
    iio.imwrite(path, list(frames), duration=50, loop=0)
    return path


def test_each_tile_plays_its_own_gif_and_a_short_one_holds_its_last_frame(tmp_path):
    a = solid_gif(tmp_path / "a.gif", [RED, GREEN, BLUE, RED])
    b = solid_gif(tmp_path / "b.gif", [BLUE, GREEN])
    out = gif_grid([[a, None], [b, a]], tmp_path / "grid.gif", tile=16)
    frames = iio.imread(out, index=None)[..., :3]
    assert frames.shape == (4, 32, 32, 3)  # the longest clip's length; 2 x 2 tiles of 16 px
    tile = {
        (i, j): frames[:, 16 * i : 16 * i + 16, 16 * j : 16 * j + 16]
        for i in (0, 1)
        for j in (0, 1)
    }
    for t, color in enumerate([RED, GREEN, BLUE, RED]):
        assert (tile[0, 0][t] == color).all() and (tile[1, 1][t] == color).all()
    for t, color in enumerate([BLUE, GREEN, GREEN, GREEN]):  # b ends after 2 frames: holds GREEN
        assert (tile[1, 0][t] == color).all()
    assert (tile[0, 1] == 160).all()  # no GIF: grey


def test_stride_scale_and_captions_set_the_frame_size(tmp_path):
    a = solid_gif(tmp_path / "a.gif", [RED, GREEN, BLUE, RED, GREEN], side=32)
    out = gif_grid(
        [[a, a]], tmp_path / "grid.gif", labels=[["x", "y"]], row_titles=["row"], tile=8, stride=2
    )
    frames = iio.imread(out, index=None)[..., :3]
    assert frames.shape == (3, 2 * LABEL_HEIGHT + 8, 16, 3)  # frames 0, 2, 4; title + caption
    body = frames[:, 2 * LABEL_HEIGHT :, :8]
    for t, color in enumerate([RED, BLUE, GREEN]):
        assert (body[t] == color).all()


def test_bad_grids_are_refused_with_the_argument_named(tmp_path):
    a = solid_gif(tmp_path / "a.gif", [RED])
    with pytest.raises(UsageError, match="every row as long"):
        gif_grid([[a], [a, a]], tmp_path / "g.gif")
    with pytest.raises(UsageError, match=r"tiles\[0\]\[1\]"):
        gif_grid([[a, tmp_path / "missing.gif"]], tmp_path / "g.gif")
    with pytest.raises(UsageError, match="labels"):
        gif_grid([[a]], tmp_path / "g.gif", labels=[["x", "y"]])
    with pytest.raises(UsageError, match="every tile is None"):
        gif_grid([[None]], tmp_path / "g.gif")
    assert not (tmp_path / "g.gif").exists()


def test_policy_grid_places_each_run_by_task_and_method_lowest_seed_first(tmp_path):
    colors = {
        ("left-arm-up", "sdtw+"): RED,
        ("left-arm-up", "ot"): GREEN,
        ("both-arms-out", "ot"): BLUE,
    }
    for (task, method), color in colors.items():
        for seed in (3, 1):  # seed 1 is shown; seed 3's tiles would be white
            run = tmp_path / "runs" / task / method / f"sac-seed{seed}"
            config = HumanoidConfig(task=task, reward=method, seed=seed, steps=4000)
            fake_run(run, config, 0.5)
            solid_gif(run / "policy.gif", [color if seed == 1 else (255, 255, 255)] * 2)
    out = policy_grid(
        tmp_path,
        tmp_path / "grid.gif",
        tasks=["left-arm-up", "both-arms-out"],
        methods=["sdtw+", "ot"],
        tile=16,
    )
    frames = iio.imread(out, index=None)[..., :3]
    band = 2 * LABEL_HEIGHT + 16  # a row: title, captions, tiles
    assert frames.shape[1:] == (2 * band, 32, 3)

    def body(i: int, j: int) -> np.ndarray:
        return frames[:, band * i + 2 * LABEL_HEIGHT : band * (i + 1), 16 * j : 16 * j + 16]

    assert (body(0, 0) == RED).all() and (body(0, 1) == GREEN).all()
    assert (body(1, 0) == 160).all() and (body(1, 1) == BLUE).all()  # both-arms-out has no sdtw+
    with pytest.raises(UsageError, match="seed 7"):
        policy_grid(tmp_path, tmp_path / "none.gif", seed=7)
