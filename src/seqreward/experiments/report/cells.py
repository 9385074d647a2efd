"""The cells of a report's tables and CSVs: numbers as text, undefined values (NaN) marked."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def number_text(x: float | None, digits: int = 2) -> str:
    """A table cell: ``x`` with ``digits`` decimals, or ``n/a`` when undefined (None, NaN)."""
    return "n/a" if x is None or not np.isfinite(x) else f"{x:.{digits}f}"


def interval_text(low: float, high: float, why: str = "1 seed") -> str:
    """A table cell: the CI ``[low, high]``, or ``n/a (why)`` when either bound is undefined."""
    if not (np.isfinite(low) and np.isfinite(high)):
        return f"n/a ({why})"
    return f"[{low:.2f}, {high:.2f}]"


def count_span(values: Sequence[float]) -> str:
    """Counts of a cell's runs as text: ``n``, ``low-high``, or ``-`` when none is known."""
    known = sorted({int(v) for v in values if np.isfinite(v)})
    if not known:
        return "-"
    return str(known[0]) if len(known) == 1 else f"{known[0]}-{known[-1]}"


def csv_number(x: float) -> float | str:
    """A CSV cell: the number rounded, or empty when undefined (NaN)."""
    return round(float(x), 4) if np.isfinite(x) else ""


def csv_count(x: float) -> int | str:
    """A count's CSV cell: the whole number, or empty when unknown (NaN)."""
    return int(x) if np.isfinite(x) else ""
