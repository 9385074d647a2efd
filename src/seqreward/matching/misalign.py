"""ORCA's random misalignment of a demonstration (Huey et al., ICML 2025), for any sequence."""

from __future__ import annotations

import numpy as np

__all__ = ["misaligned_indices"]


def misaligned_indices(
    length: int, misalign: str, sections: int, rng: np.random.Generator, end: int | None = None
) -> list[int]:
    """ORCA's random misalignment of a ``length``-frame sequence (Huey et al., 2025).

    The first ``end`` frames (default: all) are split into 5 even sections, ``sections`` of
    them drawn at random and warped: ``fast`` keeps every k-th frame of the section, k drawn
    from {2, 4, 6, 8, 10}; ``slow`` repeats each of its frames 1-5 extra times (drawn per
    frame). Frames after ``end`` are dropped.

    Returns:
        The kept frame indices, in order.
    """
    if misalign not in ("fast", "slow"):
        raise ValueError(f"misalign must be 'fast' or 'slow', got {misalign!r}.")
    if not 1 <= sections <= 5:
        raise ValueError(f"sections must be 1-5 (of the sequence's 5), got {sections}.")
    end = length if end is None else end
    bounds = np.linspace(0, end, 6).round().astype(int)
    warped = set(rng.choice(5, size=sections, replace=False).tolist())
    indices: list[int] = []
    for k in range(5):
        section = list(range(bounds[k], bounds[k + 1]))
        if k in warped and section:
            if misalign == "fast":
                section = section[:: int(rng.choice([2, 4, 6, 8, 10]))]
            else:
                section = [i for i in section for _ in range(1 + int(rng.integers(1, 6)))]
        indices += section
    return indices
