"""What every benchmark report records: the commit, the date and the machine; CSV writing."""

from __future__ import annotations

import csv
import datetime
import io
import os
import platform
import subprocess
from pathlib import Path

from skyhaul_opt.fileio import atomic_write_text


def commit() -> str:
    """Short hash of the checked-out commit, or ``unknown`` outside a git checkout."""
    try:
        return subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def provenance() -> str:
    """``commit abc1234, 2026-12-13, 2 cores, CPython 3.11.7``."""
    return (
        f"commit {commit()}, {datetime.date.today().isoformat()}, {os.cpu_count()} cores,"
        f" {platform.python_implementation()} {platform.python_version()}"
    )


def write_csv(path: Path, header: list[str], rows: list) -> None:
    """Write a CSV file atomically."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    atomic_write_text(path, buffer.getvalue())
