"""Every script in examples/ runs from the repository root and does what its docstring says."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))


def _run(script: Path, *args: str) -> str:
    result = subprocess.run(
        [sys.executable, str(script), *args], cwd=ROOT, capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, result.stderr
    return result.stdout


def test_there_are_three_examples():
    """Solve and plot; the MILP with a time limit; migrate and export."""
    assert [p.name for p in EXAMPLES] == [
        "migrate_and_export.py",
        "milp_with_a_time_limit.py",
        "solve_and_plot.py",
    ]


def test_solve_and_plot_writes_both_maps(tmp_path):
    """Both summaries are printed and the picture is a PNG."""
    out = _run(ROOT / "examples" / "solve_and_plot.py", "--out", str(tmp_path))
    assert "method    two-step" in out and "method    lns" in out
    assert (tmp_path / "exp1-far.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_milp_example_reports_a_proof_on_its_grid():
    """exp1-near's MILP is proven optimal within the limit, with its bound and grid."""
    out = _run(ROOT / "examples" / "milp_with_a_time_limit.py")
    assert "status optimal: 1 relays" in out and "bound 1.0, gap 0.0" in out and "grid polar" in out


def test_migrate_and_export_writes_the_missions(tmp_path):
    """The four vehicles' PX4 missions and the manifest are written."""
    out = _run(ROOT / "examples" / "migrate_and_export.py", "--out", str(tmp_path))
    assert "files written" in out
    manifest = json.loads((tmp_path / "missions.json").read_text())
    assert manifest["firmware"] == "px4"
    assert sorted(p.suffix for p in tmp_path.iterdir()) == [".json"] + [".plan"] * 4
