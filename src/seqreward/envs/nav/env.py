"""2D-Navigation: the paper's 3x5 gridworld with a wall in the middle row.

Rows are counted from the top. The agent starts at (1, 0); cells (1, 1)-(1, 3) are obstacles.
Actions: 0 down, 1 right, 2 up, 3 left, 4 stay; a move into the border or an obstacle leaves the
agent in place. An episode lasts ``episode_length`` steps (8: the correct path needs exactly 8
moves) and then *terminates* (the time step is part of the observation, so there is nothing to
bootstrap past the end). The learner frame of a step is the cell after the move (``info["cell"]``);
the reset cell is not a frame.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from seqreward.distance import GridDistance
from seqreward.errors import UsageError

N_ROWS, N_COLS = 3, 5
START = (1, 0)
OBSTACLES = ((1, 1), (1, 2), (1, 3))
ACTIONS = ((1, 0), (0, 1), (-1, 0), (0, -1), (0, 0))
ACTION_NAMES = ("down", "right", "up", "left", "stay")

DEMOS: dict[str, tuple[tuple[int, int], ...]] = {
    "constant-pace": ((0, 3), (2, 3)),
    "variable-pace": ((0, 3), (1, 4), (2, 3)),
}


def free_cells(obstacles: Sequence[tuple[int, int]] = OBSTACLES) -> np.ndarray:
    """(3, 5) boolean array, True where the agent may stand."""
    free = np.ones((N_ROWS, N_COLS), dtype=bool)
    for cell in obstacles:
        free[cell] = False
    return free


def grid_distance() -> GridDistance:
    """The shortest-path cost of the paper's grid (its ``max_cost`` is 6)."""
    return GridDistance(free_cells())


def parse_demo(spec: str) -> tuple[tuple[int, int], ...]:
    """A demonstration by name (``constant-pace``, ``variable-pace``), as cells ``"0,3 2,3"``
    (also ``;``-separated), or as a path to a text/JSON file holding such cells.

    Returns:
        The demonstration's cells, each (row, col), the start excluded.
    """
    if spec in DEMOS:
        return DEMOS[spec]
    text = spec
    path = Path(spec)
    if path.suffix in {".txt", ".json", ".csv"} or path.is_file():
        if not path.is_file():
            raise UsageError(f"demo file {spec!r} does not exist.")
        text = path.read_text()
    tokens = [token for token in re.split(r"[\s,;()\[\]]+", text) if token]
    numbers = (
        [int(token) for token in tokens] if all(t.lstrip("-").isdigit() for t in tokens) else []
    )
    if not numbers or len(numbers) % 2:
        names = ", ".join(DEMOS)
        raise UsageError(
            f"demo {spec!r} is neither a known demo ({names}) nor a list of row,col cells "
            "such as '0,3 2,3'."
        )
    cells = tuple(zip(numbers[0::2], numbers[1::2], strict=True))
    free = free_cells()
    for r, c in cells:
        if not (0 <= r < N_ROWS and 0 <= c < N_COLS) or not free[r, c]:
            raise UsageError(f"demo cell ({r},{c}) is outside the 3x5 grid or an obstacle.")
    return cells


def visited_in_order(cells: Sequence[tuple[int, int]], demo: Sequence[tuple[int, int]]) -> float:
    """Fraction of demo cells the learner visits in the demonstration's order.

    Scans the learner's cells once, advancing to the next demo cell whenever the current one is
    reached.
    """
    matched = 0
    for cell in cells:
        if matched < len(demo) and tuple(cell) == tuple(demo[matched]):
            matched += 1
    return matched / len(demo)


OBSERVATIONS = ("onehot", "coords", "release")


class GridNavEnv(gym.Env):
    """The paper's 2D-Navigation gridworld.

    Action: ``Discrete(5)``. The environment's own reward is 0: the task is defined by a
    demonstration, and the sequence reward is computed from ``info["cell"]`` at episode end.

    Observations (``observation=``):

    * ``"onehot"`` (default): float32 (15 + episode_length + 1,), a one-hot of the cell (row-major
      over the 3x5 grid) then a one-hot of the time step 0..episode_length: the cell and the
      time are each one input, so a small policy can act on either.
    * ``"coords"``: float32 ``[row / 2, col / 4, t / episode_length]``, position and time as
      scaled numbers.
    * ``"release"``: float32 ``[row, col]`` with no time step, *one step late* (``step`` returns
      the cell before the move, ``reset`` the start), as the authors' release observes. Only the
      observation lags: the learner frames in ``info["cell"]`` are always the cell after the move.

    Args:
        episode_length: steps per episode (8).
        block_revisits: the authors' release also blocks moves into a cell already visited in the
            episode; off by default (the paper does not mention it).
        demo: cells drawn and numbered by ``render`` (optional).
        render_mode: ``"rgb_array"`` or None.
        observation: ``"onehot"``, ``"coords"`` or ``"release"`` (see above).
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        episode_length: int = 8,
        block_revisits: bool = False,
        demo: Sequence[tuple[int, int]] | str | None = None,
        render_mode: str | None = None,
        observation: str = "onehot",
    ) -> None:
        if int(episode_length) < 1:
            raise ValueError(f"episode_length must be >= 1, got {episode_length}.")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}.")
        if observation not in OBSERVATIONS:
            raise ValueError(
                f"observation must be one of {', '.join(OBSERVATIONS)}, got {observation!r}."
            )
        self.episode_length = int(episode_length)
        self.block_revisits = bool(block_revisits)
        self.demo = parse_demo(demo) if isinstance(demo, str) else tuple(demo or ())
        self.render_mode = render_mode
        self.free = free_cells()
        self.observation = observation
        if observation == "onehot":
            size, high = N_ROWS * N_COLS + self.episode_length + 1, 1.0
        elif observation == "coords":
            size, high = 3, 1.0
        else:
            size, high = 2, float(max(N_ROWS, N_COLS) - 1)
        self.observation_space = gym.spaces.Box(0.0, high, shape=(size,), dtype=np.float32)
        self.action_space = gym.spaces.Discrete(len(ACTIONS))
        self.cell = START
        self.observed_cell = START
        self.t = 0
        self.visited: set[tuple[int, int]] = set()
        self.path: list[tuple[int, int]] = []

    def _obs(self) -> np.ndarray:
        r, c = self.cell
        if self.observation == "onehot":
            obs = np.zeros(self.observation_space.shape, dtype=np.float32)
            obs[r * N_COLS + c] = 1.0
            obs[N_ROWS * N_COLS + self.t] = 1.0
            return obs
        if self.observation == "coords":
            return np.array(
                [r / (N_ROWS - 1), c / (N_COLS - 1), self.t / self.episode_length],
                dtype=np.float32,
            )
        return np.array(self.observed_cell, dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.cell = START
        self.observed_cell = START
        self.t = 0
        self.visited = {START}
        self.path = [START]
        return self._obs(), {"cell": self.cell}

    def step(self, action: int):
        if not self.action_space.contains(action):
            raise ValueError(f"action must be an integer in [0, 5), got {action!r}.")
        self.observed_cell = self.cell  # the release's observation lags one step
        dr, dc = ACTIONS[int(action)]
        r, c = self.cell[0] + dr, self.cell[1] + dc
        target = (r, c)
        if (
            0 <= r < N_ROWS
            and 0 <= c < N_COLS
            and self.free[r, c]
            and not (self.block_revisits and target in self.visited and target != self.cell)
        ):
            self.cell = target
        self.visited.add(self.cell)
        self.path.append(self.cell)
        self.t += 1
        terminated = self.t >= self.episode_length
        return self._obs(), 0.0, terminated, False, {"cell": self.cell}

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        return render_grid(self.path, self.demo)


def render_grid(
    path: Sequence[tuple[int, int]], demo: Sequence[tuple[int, int]] = (), cell_px: int = 48
) -> np.ndarray:
    """(3 * cell_px, 5 * cell_px, 3) uint8 image: obstacles, numbered demo cells, the path so far
    and the agent (the path's last cell)."""
    from PIL import Image, ImageDraw

    image = Image.new("RGB", (N_COLS * cell_px, N_ROWS * cell_px), (245, 245, 245))
    draw = ImageDraw.Draw(image)

    def box(cell, inset=0):
        r, c = cell
        return (
            c * cell_px + inset,
            r * cell_px + inset,
            (c + 1) * cell_px - 1 - inset,
            (r + 1) * cell_px - 1 - inset,
        )

    for r in range(N_ROWS):
        for c in range(N_COLS):
            draw.rectangle(box((r, c)), outline=(190, 190, 190))
    for cell in OBSTACLES:
        draw.rectangle(box(cell), fill=(60, 60, 60))
    for k, cell in enumerate(demo):
        draw.rectangle(box(cell, 3), fill=(255, 214, 102))
        draw.text((cell[1] * cell_px + 6, cell[0] * cell_px + 4), str(k + 1), fill=(120, 80, 0))
    centres = [((c + 0.5) * cell_px, (r + 0.5) * cell_px) for r, c in path]
    if len(centres) > 1:
        draw.line(centres, fill=(70, 130, 220), width=3)
    if path:
        draw.ellipse(box(path[-1], cell_px // 4), fill=(220, 60, 60))
    return np.asarray(image)
