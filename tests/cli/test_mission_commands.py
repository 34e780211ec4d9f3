"""solve -> migrate -> export-mission end to end, through the command line in its own process."""

from __future__ import annotations

import datetime as dt
import json
import os

import pytest

from skyhaul_opt.missions.strict import parse_plan, parse_wpl

from .test_commands import ROOT

BEFORE = ROOT / "instances" / "paper" / "exp3-before.json"


def _utc(seconds_from_now: float) -> str:
    """A start time this far from now, as --start-utc takes it."""
    when = dt.datetime.now(dt.UTC) + dt.timedelta(seconds=seconds_from_now)
    return when.strftime("%Y-%m-%dT%H:%M:%SZ")


LATER = _utc(3600.0)  # an hour ahead: more than the mandated lead time
AFTER = ROOT / "instances" / "paper" / "exp3-after.json"


@pytest.fixture(scope="module")
def exp3_files(skyhaul, tmp_path_factory) -> dict:
    """Solutions of exp3 before and after, the migration plan and a from-ground plan.

    The two ``migrate`` runs are kept (under ``"runs"``) for the tests that inspect them.
    """
    folder = tmp_path_factory.mktemp("exp3")
    files: dict = {name: folder / f"{name}.json" for name in ("old", "new", "plan", "ground")}
    for instance, name in ((BEFORE, "old"), (AFTER, "new")):
        result = skyhaul("solve", instance, "-o", files[name], "--quiet")
        assert result.returncode == 0, result.stderr
    files["runs"] = {
        "plan": skyhaul("migrate", AFTER, files["old"], files["new"], "-o", files["plan"]),
        "ground": skyhaul("migrate", AFTER, files["new"], "--from-ground", "-o", files["ground"]),
    }
    return files


def test_migrate_prints_the_summary_and_writes_a_plan(exp3_files):
    """migrate -> exit 0; the summary names moves, bottleneck, layers, phases and makespan."""
    result = exp3_files["runs"]["plan"]
    assert result.returncode == 0, result.stderr
    for fragment in ("moves", "bottleneck", "layers", "phase", "makespan", "separation"):
        assert fragment in result.stdout
    document = json.loads(exp3_files["plan"].read_text())
    assert document["vehicles"], "the plan lists the vehicles"


def test_migrate_from_ground_takes_only_the_new_configuration(exp3_files):
    """--from-ground with NEW alone -> exit 0 and every relay launches."""
    result = exp3_files["runs"]["ground"]
    assert result.returncode == 0, result.stderr
    assert " launch" in result.stdout and "0 launch" not in result.stdout


@pytest.mark.parametrize(
    ("file_format", "firmware", "extra", "sync"),
    [
        ("plan", "px4", [], "hold"),
        ("wpl", "ardupilot", ["--sync", "utc", "--start-utc", LATER], "utc"),
        ("wpl", "ardupilot", [], "hold"),
        ("plan", "ardupilot", ["--sync", "hold"], "hold"),
    ],
)
def test_export_mission_writes_strictly_valid_files(
    skyhaul, exp3_files, tmp_path, file_format, firmware, extra, sync
):
    """Every format and firmware: exit 0, one strictly valid file per vehicle, a manifest."""
    out = tmp_path / "missions"
    result = skyhaul(
        "export-mission",
        AFTER,
        exp3_files["plan"],
        "--format",
        file_format,
        "--firmware",
        firmware,
        "--out",
        out,
        *extra,
    )
    assert result.returncode == 0, result.stderr
    assert f"sync        {sync}" in result.stdout
    manifest = json.loads((out / "missions.json").read_text())
    assert manifest["sync"]["method"] == sync
    files = sorted(p for p in out.iterdir() if p.name != "missions.json")
    plan = json.loads(exp3_files["plan"].read_text())
    assert len(files) == len(plan["vehicles"])
    for path in files:
        text = path.read_text()
        if file_format == "plan":
            items, _home, fence = parse_plan(text, str(path))
            assert fence, f"{path.name} carries a geofence"
        else:
            items = parse_wpl(text, str(path))
        assert len(items) > 3, f"{path.name} has mission items"


def test_export_of_an_initial_deployment(skyhaul, exp3_files, tmp_path):
    """A from-ground plan exports like a migration: exit 0, a file for every vehicle."""
    out = tmp_path / "ground"
    result = skyhaul("export-mission", AFTER, exp3_files["ground"], "--out", out)
    assert result.returncode == 0, result.stderr
    plan = json.loads(exp3_files["ground"].read_text())
    assert len(list(out.glob("*.plan"))) == len(plan["vehicles"])


@pytest.mark.parametrize(
    ("extra", "field"),
    [
        (["--start-utc", "tomorrow at ten"], "--start-utc"),
        (["--home", "APP1=91,0,10"], "--home"),
        (["--home", "APP1"], "--home"),
        (["--margin", "0.5"], "margin"),
        (["--start-utc", "9999-12-31T23:59:59Z"], "--start-utc"),
        (["--start-utc", "0001-01-01T00:00:00Z"], "--start-utc"),
        (["--start-utc", LATER], "--start-utc"),  # a clock for hold sync
        (["--sync", "utc", "--start-utc", _utc(30.0)], "--start-utc"),  # too little lead
        (["--sync", "utc"], "--start-utc"),
        (["--vehicle-params", "/nonexistent/vehicle.parm"], "vehicle.parm"),
        (["--max-start-skew", "-1"], "--max-start-skew"),
    ],
)
def test_bad_export_arguments_give_one_line_and_exit_2(skyhaul, exp3_files, tmp_path, extra, field):
    """A bad argument -> exit 2, one line naming it, no traceback, nothing written."""
    out = tmp_path / "never"
    result = skyhaul("export-mission", AFTER, exp3_files["plan"], "--out", out, *extra)
    assert result.returncode == 2, result.stdout + result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0], result.stderr
    assert "Traceback" not in result.stderr
    assert not out.exists()


def test_export_without_an_origin_names_the_field(skyhaul, exp3_files, tmp_path):
    """An instance without a geodetic origin -> exit 2 and the message names ``origin``."""
    no_origin = ROOT / "instances" / "paper" / "exp1-near.json"
    result = skyhaul("export-mission", no_origin, exp3_files["plan"], "--out", tmp_path / "x")
    assert result.returncode == 2
    assert "origin" in result.stderr and "Traceback" not in result.stderr


def test_migrate_with_a_missing_configuration_is_a_one_line_error(skyhaul, exp3_files, tmp_path):
    """migrate with NEW only (no --from-ground) -> exit 2 and a one-line message."""
    result = skyhaul("migrate", AFTER, exp3_files["new"], "-o", tmp_path / "p.json")
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and "OLD and NEW" in result.stderr
    assert not (tmp_path / "p.json").exists()


@pytest.mark.parametrize("blocker", ["fifo", "folder-as-manifest"])
def test_a_second_export_blocked_by_a_non_regular_target_leaves_the_first_intact(
    skyhaul, exp3_files, tmp_path, blocker
):
    """Every target is checked before anything is written or removed.

    Before, the manifest was deleted first and the mission files were checked one by one as
    they were written: a FIFO in place of one file left the folder half rewritten without its
    manifest, and a folder named missions.json was a traceback (found in review).
    """
    out = tmp_path / "missions"
    first = skyhaul("export-mission", AFTER, exp3_files["plan"], "--out", out)
    assert first.returncode == 0, first.stderr
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    if blocker == "fifo":
        victim = next(p for p in out.iterdir() if p.suffix == ".plan")
        victim.unlink()
        os.mkfifo(victim)
        before.pop(victim.name)
    else:
        (out / "missions.json").unlink()
        (out / "missions.json").mkdir()
        before.pop("missions.json")
    again = skyhaul("export-mission", AFTER, exp3_files["plan"], "--out", out)
    assert again.returncode == 2, again.stderr
    lines = again.stderr.strip().splitlines()
    assert len(lines) == 1 and "--out" in lines[0] and "Traceback" not in again.stderr
    after = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    assert after == before
