"""skyhaul solve with the heuristics and baselines, through the real executable."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "instances" / "paper"


def test_two_step_is_the_default_method(skyhaul, tmp_path):
    """Without --method, solve runs two-step; the file records it and the radial count."""
    out = tmp_path / "s.json"
    result = skyhaul("solve", PAPER / "exp1-near.json", "-o", out)
    assert result.returncode == 0, result.stderr
    assert "method    two-step" in result.stdout and "relays    1" in result.stdout
    document = json.loads(out.read_text())
    assert document["method"] == "two-step"
    assert document["statistics"]["radial_relays"] == 2


@pytest.mark.parametrize("method", ["air-part", "maxcap", "steiner-mst", "min-drone"])
def test_every_baseline_runs_and_verifies(skyhaul, method, tmp_path):
    """Each baseline writes a solution that skyhaul verify accepts."""
    out = tmp_path / "s.json"
    result = skyhaul("solve", PAPER / "exp2.json", "--method", method, "-o", out, "--quiet")
    assert result.returncode == 0, result.stderr
    assert skyhaul("verify", PAPER / "exp2.json", out).returncode == 0


def test_the_papers_threshold_and_a_budget(skyhaul, tmp_path):
    """exp1-far at lambda 0.75 needs one relay; --budget 1 maximizes lambda (about 0.79)."""
    result = skyhaul("solve", PAPER / "exp1-far.json", "--target-lambda", "0.75")
    assert "relays    1" in result.stdout
    out = tmp_path / "b.json"
    result = skyhaul(
        "solve", PAPER / "exp1-far.json", "--budget", "1", "--yaw-step", "5", "-o", out
    )
    assert result.returncode == 0, result.stderr
    metrics = json.loads(out.read_text())["metrics"]
    assert metrics["relays"] <= 1 and 0.77 <= metrics["lambda"] <= 0.81


def test_options_a_method_does_not_take_are_refused(skyhaul):
    """--max-hop is for steiner-mst, --no-refine for two-step, --budget not for maxcap."""
    for args in (
        ("--method", "two-step", "--max-hop", "200"),
        ("--method", "maxcap", "--budget", "1"),
        ("--method", "air-part", "--no-refine"),
        ("--method", "two-step", "--ring-step", "20"),
    ):
        result = skyhaul("solve", PAPER / "exp1-near.json", *args, "--quiet")
        assert result.returncode == 2, args
        assert "does not apply to --method" in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1
