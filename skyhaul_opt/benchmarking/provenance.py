"""What every benchmark report records: the commit, the date and the machine."""

from __future__ import annotations

import datetime
import os
import platform
import subprocess
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]


def commit(where: Path | None = None) -> str:
    """Short hash of the package's checkout (``-dirty`` with local changes), or ``unknown``.

    ``where`` defaults to the package's own folder, so the commit is the code's whatever the
    current directory (an installed, non-editable package has none: ``unknown``).
    """
    where = PACKAGE if where is None else where

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", *args], capture_output=True, text=True, check=True, cwd=where
        ).stdout.strip()

    try:
        head = git("rev-parse", "--short", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return f"{head}-dirty" if dirty else head


def provenance() -> str:
    """``commit abc1234, 2026-12-13, 2 cores, CPython 3.11.7``."""
    return (
        f"commit {commit()}, {datetime.date.today().isoformat()}, {os.cpu_count()} cores,"
        f" {platform.python_implementation()} {platform.python_version()}"
    )
