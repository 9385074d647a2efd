"""Whole episodes -> per-step rewards: :class:`SequenceReward` (frames (B, T, ...) against one
demonstration (M, ...) -> rewards (B, T)) and :func:`check_demo`, which vets a demonstration
for a distance before any episode is scored."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from seqreward.errors import UsageError
from seqreward.rewards import sequence_reward

Distance = Callable[[np.ndarray, np.ndarray], np.ndarray]

OPEN_END_METHODS = ("dtw", "sdtw", "dtw+", "sdtw+")
FIRST_EPISODE_EPS = 1e-5  # the releases' guard in 10 / (|first episode's return| + 1e-5)


class SequenceReward:
    """Per-step rewards of whole episodes against one demonstration.

    Args:
        demo: (M, ...) demonstration frames, already in the space ``distance`` compares (for
            a visual distance: the demonstration's encodings).
        distance: ``(learner (B, T, ...), demo (M, ...)) -> cost (B, T, M)``.
        method: a :data:`seqreward.METHODS` name.
        scale: multiplies the rewards (1).
        featurize: optional ``frames (B, T, ...) -> (B, T, ...)`` applied to learner frames
            before the distance (e.g. a visual encoder: images -> encodings).
        step_weight: optional ``featurized (B, T, ...) -> (B, T)`` multiplying each step's
            reward after matching (e.g. the visual encoder's confidence).
        first_episode_scale: None (default) or a target ``c``: the ORCA and TemporalOT
            releases' scaling (``c = 10`` there). The first episode this object scores fixes
            ``episode_scale = c / (|sum of its rewards| + 1e-5)`` (with several episodes in the
            first call: the first of the batch), and every reward, that episode's included, is
            multiplied by it from then on; ``scale`` applies on top. Stateful: a resumed run
            must restore :attr:`episode_scale`.
        demo_name: what the demonstration is called in error messages (e.g. its file).
        **options: passed to :func:`seqreward.sequence_reward`; a temperature given as
            ``"auto"`` (``gamma``, ``tau``, ``eps``) is a multiple of this demo's cost scale
            (:func:`seqreward.distance.demo_cost_scale`, computed here once).

    Raises:
        UsageError: on construction, for a demo that is empty, not (M, ...) frames, holds NaN
            or inf (naming the frames), or that ``distance`` cannot compare with itself (its
            frames are not of the rank the distance reads); and for an unknown method or option.
    """

    def __init__(
        self,
        demo: np.ndarray,
        distance: Distance,
        method: str = "sdtw+",
        scale: float = 1.0,
        featurize: Callable[[np.ndarray], np.ndarray] | None = None,
        step_weight: Callable[[np.ndarray], np.ndarray] | None = None,
        first_episode_scale: float | None = None,
        demo_name: str = "demo",
        **options: Any,
    ) -> None:
        self.demo = check_demo(demo, distance, demo_name)
        self.distance = distance
        self.method = method
        self.scale = float(scale)
        self.featurize = featurize
        self.step_weight = step_weight
        if first_episode_scale is not None and not first_episode_scale > 0:
            raise ValueError(
                f"first_episode_scale must be a positive target (10 in the releases) or None, "
                f"got {first_episode_scale!r}."
            )
        self.first_episode_scale = first_episode_scale
        self.episode_scale: float | None = None
        auto = [k for k, v in options.items() if isinstance(v, str) and v == "auto"]
        if auto and options.get("cost_scale") is None:  # gamma="auto" etc.: the demo's scale
            from seqreward.distance import demo_cost_scale

            try:
                options["cost_scale"] = demo_cost_scale(self.demo, distance)
            except ValueError as error:
                raise UsageError(f"{', '.join(auto)}='auto': {error}") from error
        self.options = options
        try:  # fail fast on the method and its options: the user's input
            sequence_reward(np.zeros((2, len(self.demo))), method, **options)
        except ValueError as error:
            raise UsageError(str(error)) from error

    @property
    def supports_open_end(self) -> bool:
        return self.method in OPEN_END_METHODS

    def __call__(self, frames: np.ndarray, open_end: bool = False) -> np.ndarray:
        """frames (B, T, ...) -> rewards (B, T) float64.

        ``open_end=True`` aligns each episode with a *prefix* of the demonstration (the
        alignment path may end at any demo frame): for episodes cut by a time limit before the
        demonstration could be finished. DTW and soft-DTW methods only.
        """
        learner = np.asarray(frames)
        if self.featurize is not None:
            learner = self.featurize(learner)
        cost = self.distance(learner, self.demo)
        options = dict(self.options)
        if open_end:
            if not self.supports_open_end:
                raise ValueError(
                    f"open-end alignment needs a DTW method ({', '.join(OPEN_END_METHODS)}), "
                    f"not {self.method!r}; use truncation='complete'."
                )
            options["open_end"] = True
        rewards = sequence_reward(cost.astype(np.float64), self.method, **options)
        if self.step_weight is not None:
            rewards = rewards * self.step_weight(learner)
        if self.first_episode_scale is not None:
            if self.episode_scale is None:
                first = abs(float(np.sum(rewards[0])))
                self.episode_scale = self.first_episode_scale / (first + FIRST_EPISODE_EPS)
            rewards = rewards * self.episode_scale
        return self.scale * rewards


def _listed(indices: np.ndarray, limit: int = 8) -> str:
    shown = ", ".join(str(int(i)) for i in indices[:limit])
    return shown + (f" and {len(indices) - limit} more" if len(indices) > limit else "")


def check_demo(demo: Any, distance: Distance, name: str = "demo") -> np.ndarray:
    """``demo`` as an array of (M, ...) frames that ``distance`` compares, or a UsageError in
    the demo's own shapes: empty, a rank below 2, a non-numeric dtype, NaN or inf frames (their
    indices), or a distance that cannot compare the demo's first frame with the demo
    (``distance(demo[None, :1], demo)`` must give finite (1, 1, M) costs)."""
    array = np.asarray(demo)
    if array.dtype == object or not (
        np.issubdtype(array.dtype, np.number) or array.dtype == np.bool_
    ):
        raise UsageError(f"{name} must be an array of numbers, got dtype {array.dtype}.")
    if array.ndim < 2:
        raise UsageError(
            f"{name} has shape {array.shape}; a demonstration is (M, ...) frames, one row per "
            f"frame (M frames of D values: (M, D); one value per frame: {name}[:, None])."
        )
    if len(array) == 0:
        raise UsageError(
            f"{name} has no frames (shape {array.shape}); a demonstration needs at least one."
        )
    finite = np.isfinite(array.reshape(len(array), -1)).all(axis=1)
    if not finite.all():
        bad = np.flatnonzero(~finite)
        raise UsageError(
            f"{name} has NaN or inf in {len(bad)} of its {len(array)} frames (frame(s) "
            f"{_listed(bad)}); fix or drop those frames before making the reward."
        )
    what = getattr(distance, "__name__", type(distance).__name__)
    try:
        cost = np.asarray(distance(array[None, :1], array))
    except (ValueError, TypeError, IndexError) as error:
        raise UsageError(
            f"{what} cannot compare {name}'s frames of shape {array.shape[1:]} ({error}); give "
            "the demo in the space the distance reads (its frame shape)."
        ) from error
    if cost.shape != (1, 1, len(array)):
        raise UsageError(
            f"{what} turned a learner batch (1, 1, {', '.join(map(str, array.shape[1:]))}) and "
            f"{name} {array.shape} into costs of shape {cost.shape}, not (1, 1, {len(array)}): "
            f"its frames are not of the rank it reads."
        )
    if not np.isfinite(cost).all():
        raise UsageError(f"{what} gives non-finite costs between {name}'s own frames.")
    return array
