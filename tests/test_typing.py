"""The package type-checks: ``mypy`` (configured in pyproject.toml) reports no issue."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_mypy_is_clean(tmp_path):
    """``mypy`` over skyhaul_opt (with the repository's configuration) finds nothing."""
    result = subprocess.run(
        [sys.executable, "-m", "mypy", "--cache-dir", str(tmp_path / "cache")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.startswith("Success: no issues found")


def test_the_package_ships_its_type_marker():
    """``skyhaul_opt/py.typed`` (PEP 561) exists, so installed users get the annotations."""
    assert (ROOT / "skyhaul_opt" / "py.typed").is_file()
