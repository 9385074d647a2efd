"""Reference episodes made from a demonstration alone, for :func:`seqreward.diagnose`.

A reward that will train must pay the episode that does the task more than the episodes that
fail in the ways a learner fails: stopping part of the way, going backwards, skipping a
section, stalling on a frame. Every reference here is the demonstration replayed at the
learner's episode length T along a *progress curve* ``u(t)`` in [0, 1] (0: the first demo
frame, 1: the last), so it needs no env:

============================  ========  =====================================================
reference                     role      progress curve
============================  ========  =====================================================
``true``                      true      even pace, first frame to last
``stops at 25/50/75%``        fails     even pace, then holds where it is (kind ``stops``)
``never moves``               fails     holds the first frame (kind ``stops``)
``reversed``                  fails     last frame to first (kind ``reversed``: Prop. 2)
``skips a section``           fails     jumps over the middle third of the demo
``holds a frame for a third`` fails     stops at the middle frame for T/3 steps, then goes on
                                        at even pace and ends two thirds of the way (kind
                                        ``stalls``)
``stalls before the end``     fails     the paper's Prop. 3 adversary: even pace three
                                        quarters of the way, holds there, and the last step
                                        moves half way to the last frame (kind ``stalls``;
                                        Prop. 3 stalls on the second-to-last frame of a short
                                        demo: on a long one that is nearly the whole task)
``twice the pace, then held`` neutral   does the task in T/2 steps and holds the last frame
``misaligned``                neutral   ORCA's random misalignment (fast or slow sections) of
                                        the true reference: the task at an uneven pace
============================  ========  =====================================================

Neutral references do the task at another pace: they are reported, never ranked against the
true one. :func:`near_demo_references` adds the episodes a learner visits before it imitates
well: the true reference with noise of half a demo step and of a whole one, and a copy offset
by half a step (kind ``near``, neutral: :func:`seqreward.diagnose` flags a temperature that
pays them next to nothing). Float frames are interpolated between neighbouring demo frames;
integer frames (grid cells) take the nearest demo frame, so every reference stays in the
distance's domain.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seqreward.matching.misalign import misaligned_indices

__all__ = [
    "NEAR_STEPS",
    "ROLES",
    "Reference",
    "demo_references",
    "demo_step",
    "near_demo_references",
    "progress_curves",
    "time_warp",
]

ROLES = ("true", "fails", "neutral", "probe")
#: The near-demo references: (name, kind of perturbation, its size in demo steps).
NEAR_STEPS = (("noise", 0.5), ("noise", 1.0), ("offset", 0.5))


@dataclass(frozen=True)
class Reference:
    """Labelled reference episodes.

    Attributes:
        name: label in tables (``"true"``, ``"stops at 50%"``, ``"scripted expert"``, ...).
        frames: (S, T, ...) S episodes of T learner frames, in the space the distance compares.
        role: ``"true"`` (does the task; exactly one per diagnosis), ``"fails"`` (ranked
            against the true one), ``"neutral"`` (the task at another pace, or a policy of
            unknown quality: shown, not ranked) or ``"probe"`` (a synthetic episode beside an
            env's own references, for the flags only: not ranked).
        kind: what a flag looks for: ``"stops"`` (pays-stopping), ``"reversed"``
            (order-blind), ``"stalls"`` (pays-stalling), or ``""``.
    """

    name: str
    frames: np.ndarray
    role: str
    kind: str = ""

    def __post_init__(self) -> None:
        if self.role not in ROLES:
            raise ValueError(f"role must be one of {ROLES}, got {self.role!r}.")
        if np.ndim(self.frames) < 2 or len(self.frames) == 0:
            raise ValueError(
                f"reference {self.name!r}: frames must be (S, T, ...) with S >= 1 episodes, got "
                f"shape {np.shape(self.frames)}."
            )


def time_warp(demo: np.ndarray, progress: np.ndarray) -> np.ndarray:
    """The demonstration read along a progress curve.

    Args:
        demo: (M, ...) demonstration frames.
        progress: (T,) positions in [0, 1] (0: frame 0, 1: frame M-1).

    Returns:
        (T, ...) frames: linear interpolation between neighbouring demo frames for float
        frames, the nearest demo frame for integer or boolean ones.
    """
    demo = np.asarray(demo)
    progress = np.asarray(progress, dtype=float)
    if progress.size and not (np.all(progress >= 0.0) and np.all(progress <= 1.0)):
        raise ValueError(
            f"progress must lie in [0, 1] (0: the demo's first frame, 1: its last), got values "
            f"in [{progress.min():g}, {progress.max():g}]; frame indices k are k / (M - 1)."
        )
    position = progress * (len(demo) - 1)
    if not np.issubdtype(demo.dtype, np.floating):
        return demo[np.rint(position).astype(int)]
    low = np.floor(position).astype(int)
    high = np.minimum(low + 1, len(demo) - 1)
    weight = (position - low).reshape(-1, *([1] * (demo.ndim - 1)))
    return (1.0 - weight) * demo[low] + weight * demo[high]


def progress_curves(n_steps: int) -> dict[str, tuple[np.ndarray, str, str]]:
    """Name -> (progress (T,), role, kind) of every demo-only reference."""
    even = np.linspace(0.0, 1.0, n_steps)
    third = max(1, round(n_steps / 3))
    held = np.concatenate([even[: n_steps // 2], np.full(third, 0.5), even[n_steps // 2 :]])
    stall = np.minimum(even, 0.75)
    stall[-1] = 0.875
    skip = np.where(even < 0.5, even * 2 / 3, 1 / 3 + even * 2 / 3)
    return {
        "true": (even, "true", ""),
        "stops at 25%": (np.minimum(even, 0.25), "fails", "stops"),
        "stops at 50%": (np.minimum(even, 0.5), "fails", "stops"),
        "stops at 75%": (np.minimum(even, 0.75), "fails", "stops"),
        "never moves": (np.zeros(n_steps), "fails", "stops"),
        "reversed": (even[::-1], "fails", "reversed"),
        "skips a section": (skip, "fails", ""),
        "holds a frame for a third": (held[:n_steps], "fails", "stalls"),
        "stalls before the end": (stall, "fails", "stalls"),
        "twice the pace, then held": (np.minimum(2.0 * even, 1.0), "neutral", ""),
    }


def demo_references(
    demo: np.ndarray,
    episode_length: int,
    seed: int = 0,
    misalign: tuple[str, ...] = ("fast", "slow"),
) -> list[Reference]:
    """The reference episodes of the module docstring, one episode each.

    Args:
        demo: (M, ...) demonstration frames, M >= 2.
        episode_length: T, the learner's episode length (>= 4).
        seed: draws ORCA's misalignment (one ``misaligned`` reference per entry of ``misalign``,
            3 of 5 sections warped).

    Returns:
        References with (1, T, ...) frames, the true one first.
    """
    demo = np.asarray(demo)
    if demo.ndim < 2 or len(demo) < 2:
        raise ValueError(
            f"demo must be (M, ...) frames with M >= 2, got shape {demo.shape}; a one-frame "
            "demo has no order to diagnose."
        )
    if not isinstance(episode_length, int | np.integer) or episode_length < 4:
        raise ValueError(
            f"episode_length must be a whole number of learner steps >= 4, got {episode_length!r}."
        )
    n_steps = int(episode_length)
    refs = [
        Reference(name, time_warp(demo, progress)[None], role, kind)
        for name, (progress, role, kind) in progress_curves(n_steps).items()
    ]
    rng = np.random.default_rng(seed)
    even = np.linspace(0.0, 1.0, n_steps)
    for mode in misalign:
        kept = np.asarray(misaligned_indices(n_steps, mode, 3, rng))
        # the misaligned visit order, replayed over T steps (nearest kept step at each t)
        order = kept[np.rint(np.linspace(0, len(kept) - 1, n_steps)).astype(int)]
        refs.append(
            Reference(f"misaligned ({mode})", time_warp(demo, even[order])[None], "neutral")
        )
    return refs


def demo_step(demo: np.ndarray) -> float:
    """The demo's typical step in frame space: the median norm of its (nonzero) frame-to-frame
    differences (for a Euclidean distance, the cost scale). 0 for a demo that never moves."""
    flat = np.asarray(demo, dtype=np.float64).reshape(len(demo), -1)
    steps = np.linalg.norm(np.diff(flat, axis=0), axis=1)
    moving = steps[steps > 0]
    return float(np.median(moving)) if moving.size else 0.0


def near_demo_references(true: Reference, step: float, seed: int = 0) -> list[Reference]:
    """Episodes a learner visits on its way to imitating: ``true``'s frames with Gaussian noise
    whose root-mean-square norm per frame is 0.5 and 1 ``step``, and offset by a fixed vector
    of norm 0.5 ``step`` (:data:`NEAR_STEPS`); role ``neutral``, kind ``near``. Integer frames (grid
    cells) and a ``step`` of 0 have no such neighbours: none are made.

    Args:
        true: the reference that does the task, frames (S, T, ...).
        step: the demo's step in frame units (:func:`demo_step`).
        seed: draws the noise and the offset's direction.
    """
    frames = np.asarray(true.frames)
    if not np.issubdtype(frames.dtype, np.floating) or not step > 0:
        return []
    rng = np.random.default_rng(seed)
    size = int(np.prod(frames.shape[2:]))
    refs = []
    for kind, steps in NEAR_STEPS:
        if kind == "noise":
            shift = rng.normal(0.0, steps * step / np.sqrt(size), frames.shape)
        else:
            direction = rng.normal(size=frames.shape[2:])
            shift = steps * step * direction / np.linalg.norm(direction)
        name = f"near: {kind} {steps:g} step" + ("" if steps == 1 else "s")
        refs.append(Reference(name, frames + shift, "neutral", "near"))
    return refs
