"""Shared by the benchmark scripts: provenance (from the package) and atomic CSV writing."""

from __future__ import annotations

import csv
import io
from pathlib import Path

from skyhaul_opt.benchmarking.provenance import commit, provenance
from skyhaul_opt.fileio import atomic_write_text

__all__ = ["commit", "provenance", "write_csv"]


def write_csv(path: Path, header: list[str], rows: list) -> None:
    """Write a CSV file atomically."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    atomic_write_text(path, buffer.getvalue())
