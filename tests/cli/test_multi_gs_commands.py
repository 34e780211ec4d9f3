"""Multi-GS instances on the command line: verify, two-step-assign, milp, migrate, export.

The methods that plan for one GS refuse a multi-GS instance with one line on
``ground_stations`` and exit 2, never a plan for the wrong network.
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TWO_CLUSTERS = ROOT / "instances" / "multi-gs" / "two-clusters.json"
BOTH_GS = ROOT / "tests" / "data" / "multi_gs" / "two-clusters-both-gs.json"


def test_verify_reports_each_sessions_gs_and_the_uplinks(skyhaul):
    """``skyhaul verify``: exit 0, a GS column per session and the uplink table."""
    result = skyhaul("verify", TWO_CLUSTERS, BOTH_GS)
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert "uplinks" in out and "GS-EAST           600.0         1000.0        0.600  ok" in out
    assert "B1->GS-EAST" in out and "FEASIBLE" in out
    header = next(line for line in out.splitlines() if line.startswith("session "))
    assert header.split() == [
        "session",
        "demand",
        "Mbps",
        "throughput",
        "Mbps",
        "satisfied",
        "GS",
        "route",
    ]


def test_solve_refuses_a_multi_gs_instance_in_one_line(skyhaul):
    """``skyhaul solve``: exit 2, one line naming the file, ``ground_stations`` and the method."""
    for method in ("air-part", "min-drone", "lns"):
        result = skyhaul("solve", TWO_CLUSTERS, "--method", method)
        assert result.returncode == 2 and result.stdout == ""
        (line,) = result.stderr.splitlines()
        assert line.startswith("two-clusters.json: ground_stations: ")
        assert f'method "{method}" plans for one ground station at the origin' in line


def test_two_step_with_a_budget_is_refused_on_several_gss_in_one_line(skyhaul, tmp_path):
    """``--method two-step --budget 3`` on a multi-GS instance: exit 2, one line, no file."""
    out = tmp_path / "s.json"
    twin = ROOT / "instances" / "multi-gs" / "twin-uplinks.json"
    result = skyhaul("solve", twin, "--method", "two-step", "--budget", "3", "-o", out)
    assert result.returncode == 2 and result.stdout == "" and not out.exists()
    (line,) = result.stderr.splitlines()
    assert line.startswith("twin-uplinks.json: ground_stations: two-step on several ground")
    assert "--method milp" in line


def test_two_step_assign_solves_and_writes_a_multi_gs_solution(skyhaul, tmp_path):
    """``--method two-step-assign``: exit 0, both GSs in the file, and it verifies as written."""
    out = tmp_path / "s.json"
    result = skyhaul("solve", TWO_CLUSTERS, "--method", "two-step-assign", "-o", out)
    assert result.returncode == 0, result.stderr
    assert "relays    0" in result.stdout
    assert '"ground_stations"' in out.read_text()
    check = skyhaul("verify", TWO_CLUSTERS, out)
    assert check.returncode == 0 and "FEASIBLE" in check.stdout


def test_milp_uses_both_ground_stations_and_the_pyomo_build_refuses(skyhaul, tmp_path):
    """``--method milp``: both GSs, 0 relays, verified as written; ``--build pyomo``: one line."""
    out = tmp_path / "m.json"
    result = skyhaul("solve", TWO_CLUSTERS, "--method", "milp", "--time-limit", "30", "-o", out)
    assert result.returncode == 0, result.stderr
    assert "relays    0" in result.stdout and "B1->GS-EAST" in result.stdout
    check = skyhaul("verify", TWO_CLUSTERS, out)
    assert check.returncode == 0 and "FEASIBLE" in check.stdout
    refused = skyhaul("solve", TWO_CLUSTERS, "--method", "milp", "--build", "pyomo")
    assert refused.returncode == 2 and refused.stdout == ""
    (line,) = refused.stderr.splitlines()
    assert line.startswith("two-clusters.json: ground_stations: the Pyomo build")


def test_bench_gap_runs_the_multi_gs_methods_on_a_multi_gs_suite(skyhaul, tmp_path):
    """``skyhaul bench gap`` on a small-multi instance: the paper's greedy, assignment, MILP."""
    out = tmp_path / "gap"
    result = skyhaul(
        "bench", "gap", ROOT / "instances" / "small-multi", "--only", "small-multi-a2-g2-00*",
        "--out", out, "--time-limit", "2", "--no-progress",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    rows = (out / "gap.csv").read_text().splitlines()
    methods = [row.split(",")[5] for row in rows[1:]]
    assert methods == ["two-step", "two-step-assign", "milp"]
    report = (out / "gap_report.md").read_text()
    assert "| two-step |" in report and "| two-step-assign |" in report
    assert "multi-sink MILP" in report and "| air-part |" not in report


def test_migrate_and_export_between_gs_sets(skyhaul, tmp_path):
    """From the fixed GS alone to both GSs on the command line: plan, then a mission per UAV.

    ``migrate`` says that GS-EAST launches at its site; ``export-mission`` writes a file for
    each of the 33 vehicles, both GS UAVs among them.
    """
    west, both = tmp_path / "west.json", tmp_path / "both.json"
    for out, extra in ((west, ["--gs-cost", "1000"]), (both, [])):
        solved = skyhaul("solve", TWO_CLUSTERS, "--method", "two-step-assign", *extra, "-o", out)
        assert solved.returncode == 0, solved.stderr
    plan = tmp_path / "plan.json"
    migrated = skyhaul("migrate", TWO_CLUSTERS, west, both, "-o", plan)
    assert migrated.returncode == 0, migrated.stderr
    assert "gs          GS-EAST launches at its site" in migrated.stdout
    assert "27 land" in migrated.stdout
    exported = skyhaul("export-mission", TWO_CLUSTERS, plan, "--out", tmp_path / "missions")
    assert exported.returncode == 0, exported.stderr
    files = sorted(p.name for p in (tmp_path / "missions").iterdir())
    assert {"GS.plan", "GS-EAST.plan", "missions.json"} <= set(files) and len(files) == 34
