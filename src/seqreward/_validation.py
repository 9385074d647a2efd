"""Input checks shared by every public function.

Validation happens once, at the public boundary; the compiled kernels behind it trust their input.
"""

from __future__ import annotations

import numpy as np


def as_cost_batch(cost: object, name: str = "cost") -> tuple[np.ndarray, bool]:
    """Check a cost matrix and view it as a batch.

    Args:
        cost: (T, M) or (B, T, M) real array: T learner frames, M demonstration frames.
        name: the argument's name, used in error messages.

    Returns:
        ``(batch, was_single)``: ``batch`` is a C-contiguous float32/float64 array of shape
        (B, T, M) (integer input becomes float64); ``was_single`` tells whether the input had no
        batch axis, so results can be returned without one.
    """
    array = np.asarray(cost)
    if array.dtype == object or not np.issubdtype(array.dtype, np.number):
        raise ValueError(f"{name} must be a real-valued array, got dtype {array.dtype}.")
    if np.iscomplexobj(array):
        raise ValueError(f"{name} must be real-valued, got complex dtype {array.dtype}.")
    if array.ndim not in (2, 3):
        raise ValueError(
            f"{name} must have shape (T, M) or (B, T, M), got ndim={array.ndim} "
            f"(shape {array.shape}); stack episodes of equal length along a first axis."
        )
    if 0 in array.shape:
        raise ValueError(
            f"{name} has an empty axis (shape {array.shape}); every episode needs at least one "
            "learner frame and one demonstration frame."
        )
    if array.dtype not in (np.float32, np.float64):
        array = array.astype(np.float64)
    if not np.isfinite(array).all():
        bad = int(np.size(array) - np.count_nonzero(np.isfinite(array)))
        raise ValueError(
            f"{name} contains {bad} non-finite value(s) (NaN or inf); fix the distance that "
            "produced it, e.g. replace undefined distances by a large finite cost."
        )
    single = array.ndim == 2
    batch = np.ascontiguousarray(array[None] if single else array)
    return batch, single


def check_non_negative(value: float, name: str) -> float:
    """Return ``value`` as a float, raising ``ValueError`` when it is negative or not finite."""
    value = float(value)
    if not np.isfinite(value) or value < 0:
        raise ValueError(f"{name} must be a finite number >= 0, got {value}.")
    return value


def check_positive(value: float, name: str) -> float:
    """Return ``value`` as a float, raising ``ValueError`` unless it is finite and > 0."""
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be a finite number > 0, got {value}.")
    return value


def check_choice(value: str, name: str, choices: tuple[str, ...] | list[str]) -> str:
    """Return ``value`` when it is one of ``choices``; otherwise list the valid ones."""
    if value not in choices:
        valid = ", ".join(repr(c) for c in choices)
        raise ValueError(f"unknown {name} {value!r}; valid values are {valid}.")
    return value
