"""The skyhaul commands end to end, through the real executable."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from skyhaul_opt import __version__

ROOT = Path(__file__).resolve().parents[2]
EXP1 = ROOT / "instances" / "paper" / "exp1-near.json"


def test_solve_prints_a_summary_and_writes_a_verified_solution(skyhaul, tmp_path):
    """solve -> exit 0, summary with relays/lambda/sessions; the file verifies with exit 0."""
    out = tmp_path / "solution.json"
    result = skyhaul("solve", EXP1, "--method", "min-drone", "-o", out)
    assert result.returncode == 0, result.stderr
    for fragment in ("relays    0", "lambda    0.8982", "APP1", "APP2", "time"):
        assert fragment in result.stdout
    document = json.loads(out.read_text())
    assert document["method"] == "min-drone" and document["metrics"]["feasible"] is True
    assert isinstance(document["statistics"]["solve_seconds"], float)
    verified = skyhaul("verify", EXP1, out)
    assert verified.returncode == 0 and "FEASIBLE" in verified.stdout


def test_verify_exits_1_with_reasons_when_infeasible(skyhaul, tmp_path):
    """At target 1 the MinDrone configuration of exp1-near is infeasible: exit 1, reasons."""
    out = tmp_path / "s.json"
    assert skyhaul("solve", EXP1, "--method", "min-drone", "-o", out, "--quiet").returncode == 0
    result = skyhaul("verify", EXP1, out, "--target-lambda", "1")
    assert result.returncode == 1
    assert "INFEASIBLE" in result.stdout and "overloaded" in result.stdout
    assert "below the target 1" in result.stdout


def test_verify_prints_link_radio_and_session_tables(skyhaul, tmp_path):
    """The report has per-link, per-radio and per-session tables."""
    out = tmp_path / "s.json"
    skyhaul("solve", EXP1, "-o", out, "--quiet")
    text = skyhaul("verify", EXP1, out).stdout
    for header in ("dist m", "alpha deg", "cap Mbps", "air-time", "utilization", "throughput"):
        assert header in text


def test_an_infeasible_instance_exits_3_names_the_session_and_writes_nothing(skyhaul, tmp_path):
    """A 1200 Mbps demand is refused before solving; an existing output stays untouched."""
    document = json.loads(EXP1.read_text())
    document["applications"][1]["demand_mbps"] = 1200
    instance = tmp_path / "hot.json"
    instance.write_text(json.dumps(document))
    out = tmp_path / "s.json"
    out.write_text("previous")
    result = skyhaul("solve", instance, "-o", out)
    assert result.returncode == 3
    assert result.stderr.strip().splitlines() == [result.stderr.strip()]
    assert "session APP2" in result.stderr and "hot.json" in result.stderr
    assert out.read_text() == "previous"
    assert not list(tmp_path.glob(".s.json*"))


def test_plot_writes_a_png(skyhaul, tmp_path):
    """plot -> a PNG file (checked by its signature)."""
    out = tmp_path / "s.json"
    skyhaul("solve", EXP1, "-o", out, "--quiet")
    image = tmp_path / "map.png"
    result = skyhaul("plot", EXP1, out, "-o", image)
    assert result.returncode == 0, result.stderr
    assert image.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_schema_prints_the_instance_schema(skyhaul):
    """schema prints a JSON Schema whose properties are the instance fields."""
    result = skyhaul("schema")
    schema = json.loads(result.stdout)
    assert {"name", "radio_profile", "applications", "altitude"} <= set(schema["properties"])
    assert json.loads(skyhaul("schema", "solution").stdout)["title"] == "skyhaul_opt solution"


def test_capacity_sample_then_fit_with_a_plot(skyhaul, tmp_path):
    """sample writes a CSV; fit reports coefficients and R^2, writes a profile and a plot."""
    csv = tmp_path / "m.csv"
    assert skyhaul("capacity", "sample", "-o", csv, "--seed", "3").returncode == 0
    profile = tmp_path / "mine.json"
    image = tmp_path / "surface.png"
    result = skyhaul("capacity", "fit", csv, "-o", profile, "--plot", image)
    assert result.returncode == 0, result.stderr
    assert "R^2" in result.stdout and "a = " in result.stdout
    written = json.loads(profile.read_text())
    assert written["name"] == "mine" and written["fit"]["r2_weighted"] > 0.98
    assert image.read_bytes()[:4] == b"\x89PNG"


def test_a_fitted_profile_can_be_used_by_an_instance(skyhaul, tmp_path):
    """An instance can point at the fitted profile file; solve runs with it."""
    csv = tmp_path / "m.csv"
    skyhaul("capacity", "sample", "-o", csv)
    skyhaul("capacity", "fit", csv, "-o", tmp_path / "radio.json")
    document = json.loads(EXP1.read_text())
    document["radio_profile"] = {"file": "radio.json"}
    (tmp_path / "inst.json").write_text(json.dumps(document))
    assert skyhaul("solve", tmp_path / "inst.json").returncode == 0


def test_bad_arguments_give_one_line_and_exit_2(skyhaul, tmp_path):
    """Unknown methods, bad targets and missing files are one-line errors with exit 2."""
    for args in (
        ("solve", EXP1, "--method", "simplex"),
        ("solve", EXP1, "--target-lambda", "1.5"),
        ("solve", tmp_path / "missing.json"),
        ("verify", EXP1, tmp_path / "missing.json"),
        ("capacity", "fit", tmp_path / "missing.csv", "-o", tmp_path / "p.json"),
    ):
        result = skyhaul(*args)
        assert result.returncode == 2, args
        assert len(result.stderr.strip().splitlines()) == 1, result.stderr
        assert "Traceback" not in result.stderr


def test_python_dash_m_solves_quietly(skyhaul):
    """python -m skyhaul_opt (what the ``skyhaul`` fixture runs) with --quiet prints nothing."""
    result = skyhaul("solve", EXP1, "--quiet")
    assert result.returncode == 0 and result.stdout == ""


def test_the_installed_console_script_runs_the_same_cli(skyhaul):
    """``pip install .`` installs ``skyhaul`` beside the interpreter; it is python -m skyhaul_opt.

    The only test of the script itself: every other test runs ``python -m skyhaul_opt``. A
    missing script is a failure, not a skip.
    """
    script = Path(sys.executable).parent / "skyhaul"
    assert script.is_file(), f"no skyhaul console script beside {sys.executable}: pip install ."
    result = subprocess.run(
        [str(script), "--version"],
        capture_output=True,
        text=True,
        timeout=120,
        stdin=subprocess.DEVNULL,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout == f"skyhaul_opt {__version__}\n"
    assert result.stdout == skyhaul("--version").stdout
