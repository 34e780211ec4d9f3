"""Shared by the benchmark scripts: provenance (from the package) and atomic CSV writing."""

from __future__ import annotations

import csv
import io
import statistics
import time
from collections.abc import Callable
from pathlib import Path

from skyhaul_opt.benchmarking.provenance import commit, provenance
from skyhaul_opt.safe_output import atomic_write_text

__all__ = ["commit", "median_seconds", "provenance", "write_csv"]


def median_seconds(function: Callable[[], object], repeats: int) -> tuple[float, object]:
    """Median wall time of ``function()`` over ``repeats`` runs, and its last result."""
    times, result = [], None
    for _ in range(repeats):
        begin = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - begin)
    return statistics.median(times), result


def write_csv(path: Path, header: list[str], rows: list) -> None:
    """Write a CSV file atomically."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    atomic_write_text(path, buffer.getvalue())
