"""What every benchmark report records: the code (version and commit), the date and the machine."""

from __future__ import annotations

import datetime
import os
import platform
import subprocess
from pathlib import Path

from skyhaul_opt import __version__

PACKAGE = Path(__file__).resolve().parents[1]
NAME = "skyhaul_opt"


def _git(where: Path, *args: str) -> str:
    """``git ARGS`` run in ``where``; its stripped output (raises when git fails or is absent)."""
    return subprocess.run(
        ["git", *args], capture_output=True, text=True, check=True, cwd=where
    ).stdout.strip()


def commit(where: Path | None = None) -> str | None:
    """Short hash of the package's checkout (``-dirty`` with local changes), or ``None``.

    Parameters
    ----------
    where
        The package folder (default: this package's own, so the commit is the code's whatever
        the current directory).

    Returns
    -------
    str or None
        ``None`` where the package is not a file tracked by a git checkout: an installed,
        non-editable package, or one installed in a virtual environment that happens to sit
        inside some other repository (its ``__init__.py`` is not tracked there).
    """
    where = PACKAGE if where is None else where
    try:
        _git(where, "ls-files", "--error-unmatch", "--", "__init__.py")
        head = _git(where, "rev-parse", "--short", "HEAD")
        dirty = _git(where, "status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.CalledProcessError):
        return None
    return f"{head}-dirty" if dirty else head


def code_version(where: Path | None = None) -> str:
    """``skyhaul_opt 0.1.0, commit abc1234`` in a checkout, else ``installed package ...``.

    Parameters
    ----------
    where
        The package folder (default: this package's own).

    Returns
    -------
    str
        The package version always; the commit (``-dirty`` with local changes) when the package
        is a git checkout, and ``installed package skyhaul_opt X.Y.Z`` when it is not.
    """
    found = commit(where)
    if found is None:
        return f"installed package {NAME} {__version__}"
    return f"{NAME} {__version__}, commit {found}"


def provenance(where: Path | None = None) -> str:
    """``skyhaul_opt 0.1.0, commit abc1234, 2026-12-13, 2 cores, CPython 3.11.7``.

    Parameters
    ----------
    where
        The package folder (default: this package's own).

    Returns
    -------
    str
        :func:`code_version`, the ISO date, the cores and the Python implementation and version.
    """
    return (
        f"{code_version(where)}, {datetime.date.today().isoformat()}, {os.cpu_count()} cores,"
        f" {platform.python_implementation()} {platform.python_version()}"
    )
