"""Rollout media across runs: one GIF that plays several runs' final policies side by side.

Every run writes ``policy.gif`` (one deterministic episode of its final policy). Those files are
heavy and stay out of git; a grid of a few of them, small enough to ship beside a results table,
shows at a glance what a number means (a hand that presses the button against one that stops
half way).

    seqreward.experiments.media.policy_grid(
        sweep_dir, "rollouts.gif",
        tasks=["button-press", "door-close"], methods=["sdtw+", "orca"], seed=1)

``sweep_dir`` is the directory ``seqreward sweep`` wrote, ``rollouts.gif`` the grid to write.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from seqreward.errors import UsageError

LABEL_HEIGHT = 14  # pixels of the caption strip above each tile


def _read_gif(path: Path) -> np.ndarray:
    """(T, H, W, 3) uint8 frames of a GIF."""
    import imageio.v3 as iio

    frames = np.asarray(iio.imread(path, index=None))
    if frames.ndim == 3:  # a one-frame GIF
        frames = frames[None]
    return frames[..., :3]


def _resize(frame: np.ndarray, side: int) -> np.ndarray:
    """(H, W, 3) -> (side, side * W // H, 3), area-averaged."""
    from PIL import Image

    h, w = frame.shape[:2]
    return np.asarray(Image.fromarray(frame).resize((max(1, side * w // h), side), Image.BOX))


def _caption(text: str, width: int) -> np.ndarray:
    """(LABEL_HEIGHT, width, 3) uint8: ``text`` in black on white, cut to fit."""
    from PIL import Image, ImageDraw

    strip = Image.new("RGB", (width, LABEL_HEIGHT), "white")
    draw = ImageDraw.Draw(strip)
    while text and draw.textlength(text) > width - 4:
        text = text[:-1]
    draw.text((2, 1), text, fill="black")
    return np.asarray(strip)


def gif_grid(
    tiles: Sequence[Sequence[str | Path | None]],
    out: str | Path,
    labels: Sequence[Sequence[str]] | None = None,
    row_titles: Sequence[str] | None = None,
    tile: int = 96,
    stride: int = 1,
    duration_ms: int = 80,
) -> Path:
    """Write one GIF whose frame ``t`` shows frame ``t * stride`` of every tile's GIF.

    Args:
        tiles: rows x columns of GIF paths; ``None`` leaves a grey tile.
        out: the GIF to write (atomically).
        labels: rows x columns of captions drawn above the tiles (default: none).
        row_titles: one caption per row, drawn across the whole grid above it.
        tile: height of a tile in pixels (each GIF is scaled to it, keeping its aspect).
        stride: keep every ``stride``-th frame (a smaller file).
        duration_ms: display time of one output frame.

    Returns:
        ``out``. Frames are (rows * (tile [+ LABEL_HEIGHT per caption]), sum of column
        widths, 3); a GIF shorter than the longest holds its last frame.
    """
    from seqreward.io import atomic_write

    if not tiles or not all(tiles) or len({len(row) for row in tiles}) != 1:
        raise UsageError("tiles must be a non-empty rows x columns list, every row as long.")
    if labels is not None and [len(r) for r in labels] != [len(r) for r in tiles]:
        raise UsageError("labels must have the shape of tiles (one caption per tile).")
    if row_titles is not None and len(row_titles) != len(tiles):
        raise UsageError(f"row_titles needs one title per row ({len(tiles)}).")
    if tile < 8 or stride < 1 or duration_ms < 1:
        raise UsageError(
            f"need tile >= 8 pixels, stride >= 1, duration_ms >= 1; got {tile}, {stride}, "
            f"{duration_ms}."
        )
    clips = {}
    for i, row in enumerate(tiles):
        for j, path in enumerate(row):
            if path is None:
                continue
            if not Path(path).is_file():
                raise UsageError(f"tiles[{i}][{j}]: no GIF at {path}.")
            clips[i, j] = [_resize(f, tile) for f in _read_gif(Path(path))[::stride]]
    if not clips:
        raise UsageError("every tile is None: nothing to show.")
    widths = [
        max((clips[i, j][0].shape[1] for i in range(len(tiles)) if (i, j) in clips), default=tile)
        for j in range(len(tiles[0]))
    ]
    length = max(len(c) for c in clips.values())
    captions = (
        {(i, j): _caption(labels[i][j], widths[j]) for i, j in np.ndindex(len(tiles), len(widths))}
        if labels is not None
        else {}
    )
    titles = [_caption(t, sum(widths)) for t in row_titles] if row_titles is not None else []
    frames = []
    for t in range(length):
        rows = []
        for i, row in enumerate(tiles):
            cells = []
            for j in range(len(row)):
                body = np.full((tile, widths[j], 3), 160, np.uint8)
                if (i, j) in clips:
                    image = clips[i, j][min(t, len(clips[i, j]) - 1)]
                    body[:, : image.shape[1]] = image[:, : widths[j]]
                if captions:
                    body = np.concatenate([captions[i, j], body])
                cells.append(body)
            band = np.concatenate(cells, axis=1)
            if titles:
                band = np.concatenate([titles[i], band])
            rows.append(band)
        frames.append(np.concatenate(rows, axis=0))

    import imageio.v3 as iio

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(out, lambda tmp: iio.imwrite(tmp, frames, duration=duration_ms, loop=0))
    return out


def policy_grid(
    root: str | Path,
    out: str | Path,
    tasks: Sequence[str] | None = None,
    methods: Sequence[str] | None = None,
    seed: int | None = None,
    score: str = "final_success",
    tile: int = 128,
    stride: int = 1,
) -> Path:
    """A :func:`gif_grid` of the final policies of a sweep's runs: a row per task, a column
    per method, each tile the run's ``policy.gif`` captioned with its method, seed and ``score``.

    Args:
        root: a sweep directory (or any directory holding finished run directories).
        out: the GIF to write.
        tasks, methods: rows and columns, in this order (default: every one found, sorted).
        seed: the seed shown (default: for each cell, the lowest seed with a ``policy.gif``).
        score: a summary score to print in each caption (``seqreward report``'s names).
        tile, stride: as in :func:`gif_grid`.

    Returns:
        ``out``.
    """
    from seqreward.experiments.report import discover_runs, score_table

    records, _ = discover_runs(Path(root))
    records = [r for r in records if (r.path / "policy.gif").is_file()]
    if seed is not None:
        records = [r for r in records if r.seed == seed]
    if not records:
        raise UsageError(
            f"no finished run under {root} has a policy.gif"
            + (f" for seed {seed}" if seed is not None else "")
            + " (runs write one when they finish; the file is not kept in git)."
        )
    if score not in records[0].scores:
        raise UsageError(f"score {score!r} is not a report score of these runs.")
    tasks = list(tasks) if tasks else sorted({r.task for r in records})
    methods = list(methods) if methods else sorted({r.reward for r in records})
    chosen = {}
    for r in sorted(records, key=lambda r: r.seed):
        chosen.setdefault((r.task, r.reward), r)
    tiles, labels = [], []
    for task in tasks:
        tiles.append([])
        labels.append([])
        for method in methods:
            run = chosen.get((task, method))
            tiles[-1].append(run.path / "policy.gif" if run else None)
            if run is None:
                labels[-1].append(f"{method}: no run")
                continue
            labels[-1].append(f"{method} s{run.seed}: {run.scores[score]:.4g}")
    long_name = score_table(records[0].env).get(score, (score, score))[1]
    titles = [f"{task}: {long_name}" for task in tasks]
    return gif_grid(tiles, out, labels, row_titles=titles, tile=tile, stride=stride)
