"""Small statistics over result rows read back from CSV (strings)."""

from __future__ import annotations

import statistics
from collections.abc import Iterable, Sequence


def number(value: str | float | None) -> float | None:
    """A CSV cell as a float (``None`` when empty)."""
    if value is None or value == "":
        return None
    return float(value)


def values(rows: Iterable[dict], column: str) -> list[float]:
    """The non-empty values of a column."""
    found = (number(r[column]) for r in rows)
    return [v for v in found if v is not None]


def median(data: Sequence[float]) -> float | None:
    """Median, or ``None`` for no data."""
    return statistics.median(data) if data else None


def mean(data: Sequence[float]) -> float | None:
    """Mean, or ``None`` for no data."""
    return statistics.fmean(data) if data else None


def fmt(value: float | None, digits: int = 2) -> str:
    """A number for a Markdown table (``-`` for none; integers without decimals)."""
    if value is None:
        return "-"
    if float(value).is_integer() and digits >= 0:
        return f"{int(value)}"
    return f"{value:.{digits}f}"
