"""The API reference (docs/api/) builds from the docstrings with no warning."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_api_reference_builds_without_warnings(tmp_path):
    """``sphinx-build -W`` (warnings are errors) over docs/api; the page documents solve."""
    result = subprocess.run(
        [sys.executable, "-m", "sphinx", "-q", "-W", "-b", "html", "docs/api", str(tmp_path)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    page = (tmp_path / "index.html").read_text()
    for name in ("skyhaul_opt.solve", "skyhaul_opt.Result", "skyhaul_opt.TwoStepParams"):
        assert f'id="{name}"' in page, name
