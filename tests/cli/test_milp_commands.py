"""skyhaul solve --method milp / milp-steiner through the real executable."""

from __future__ import annotations

import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "instances" / "paper"
COARSE = [
    "--ring-step",
    "100",
    "--angle-step",
    "30",
    "--segment-step",
    "100",
    "--corridor",
    "60",
    "--yaws",
    "4",
    "--threads",
    "1",
]


def test_milp_prints_model_size_solver_progress_status_and_time_split(skyhaul, tmp_path):
    """The summary names the model size, the status, the bound and the time split."""
    out = tmp_path / "s.json"
    result = skyhaul("solve", PAPER / "exp1-near.json", "--method", "milp", *COARSE, "-o", out)
    assert result.returncode == 0, result.stderr
    text = result.stdout
    assert "model:" in text and "yaw pairs" in text and "constraints" in text
    assert "status    optimal on its grid (proven)" in text
    assert "grid      polar rings 100 m" in text
    assert "bound     1" in text and "relays    1" in text
    assert "split     tables" in text and "handoff" in text
    assert "Solving report" in text  # the solver's own progress log
    document = json.loads(out.read_text())
    assert document["parameters"]["grid"]["ring_step_m"] == 100
    assert document["statistics"]["model"]["variables"] > 0
    assert skyhaul("verify", PAPER / "exp1-near.json", out).returncode == 0


def test_quiet_prints_nothing_and_write_model_writes_mps_and_map(skyhaul, tmp_path):
    """--quiet is silent; --write-model writes the MPS and its variable map."""
    model = tmp_path / "m.mps"
    result = skyhaul(
        "solve",
        PAPER / "exp3-after.json",
        "--method",
        "milp",
        *COARSE,
        "--quiet",
        "--write-model",
        model,
    )
    assert result.returncode == 0 and result.stdout == "" and result.stderr == ""
    assert model.exists() and (tmp_path / "m.mps.map.json").exists()


def test_milp_on_an_infeasible_instance_names_the_session_and_writes_nothing(skyhaul, tmp_path):
    """A demand above every link's capacity: exit 3 before solving, no output file."""
    document = json.loads((PAPER / "exp1-near.json").read_text())
    document["applications"][0]["demand_mbps"] = 1500
    instance = tmp_path / "hot.json"
    instance.write_text(json.dumps(document))
    out = tmp_path / "s.json"
    result = skyhaul("solve", instance, "--method", "milp", *COARSE, "-o", out)
    assert result.returncode == 3
    assert "session APP1" in result.stderr and len(result.stderr.splitlines()) == 1
    assert not out.exists()


def test_budget_with_milp_and_bad_option_combinations(skyhaul, tmp_path):
    """--budget maximizes lambda; options that do not apply are refused with exit 2."""
    result = skyhaul(
        "solve",
        PAPER / "exp1-far.json",
        "--method",
        "milp",
        *COARSE,
        "--budget",
        "1",
        "--quiet",
        "-o",
        tmp_path / "b.json",
    )
    assert result.returncode == 0, result.stderr
    assert json.loads((tmp_path / "b.json").read_text())["target_lambda"] == 0.0
    for args in (
        ("--method", "min-drone", "--budget", "1"),
        ("--method", "milp", "--solver", "no-such-solver"),
        ("--method", "milp", "--write-model", "x.txt"),
        ("--method", "milp", "--time-limit", "-2"),
    ):
        bad = skyhaul("solve", PAPER / "exp1-near.json", *args, "--quiet")
        assert bad.returncode == 2, args
        assert len(bad.stderr.strip().splitlines()) == 1 and "Traceback" not in bad.stderr
