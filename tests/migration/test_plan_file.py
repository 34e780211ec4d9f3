"""Plan files: round trips, atomic writes, and broken files refused with one-line errors."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from skyhaul_opt.cli import main
from skyhaul_opt.configuration.model import Configuration, default_ground_station
from skyhaul_opt.errors import InputError
from skyhaul_opt.migration import plan_migration, read_plan, write_plan
from skyhaul_opt.migration.plan_file import trajectories
from skyhaul_opt.migration.safety import check_separation

ROOT = Path(__file__).resolve().parents[2]
EXP3_AFTER = ROOT / "instances" / "paper" / "exp3-after.json"
BROKEN = ROOT / "tests" / "data" / "migration" / "broken"

# Every broken file is the exp3 migration plan (vehicles R1, APP1, APP2, GS) with one defect.
# Its name says the defect; the value is the field path the error must name ("" for syntax).
REJECTED = {
    "boolean-coordinate": "vehicles[0].start.x",
    "empty-trajectory": "vehicles[0].trajectory",
    "empty-vehicles": "vehicles",
    "layer-as-string": "vehicles[0].layer",
    "missing-trajectory": "vehicles[2].trajectory",
    "missing-vehicles": "vehicles",
    "nan-in-trajectory": "vehicles[0].trajectory[2][1]",
    "negative-distance": "vehicles[0].distance_m",
    "negative-phase-start": "phases[0].start_s",
    "non-monotone-time": "vehicles[0].trajectory",
    "trajectory-row-too-short": "vehicles[0].trajectory",
    "truncated": "",
    "unknown-role": "vehicles[1].role",
    "unknown-vehicle-key": "vehicles[0].speed_mps",
    "unsupported-version": "version",
    "vehicle-id-path-traversal": "vehicles[0].id",
    "wrong-format": "format",
    "negative-time": "vehicles[0].trajectory",
    "underground-trajectory": "vehicles[0].trajectory",
    "phase-ends-before-start": "phases[1]",
    "duplicate-vehicle-id": "vehicles[2].id",
    "too-few-phases": "phases",
    "end-disagrees-with-trajectory": "vehicles[2]",
    # sane ranges (skyhaul_opt/limits.py)
    "trajectory-time-1e308": "vehicles[0].trajectory",
    "layer-altitude-1e308": "vehicles[0].layer_altitude_m",
    "yaw-1e308": "vehicles[1].yaw_end_deg",
    "start-beyond-100-km": "vehicles[0].start.x",
    "makespan-of-a-year": "makespan_s",
    "nan-in-parameters": "parameters",
    "infinity-in-safety": "safety",
}


def broken_cases():
    """pytest params over every broken file."""
    return [pytest.param(name, field, id=name) for name, field in REJECTED.items()]


@pytest.fixture(scope="module")
def exp3_plans(exp3_configurations):
    """(instance, migration plan exp3-before -> exp3-after, from-ground plan of exp3-after)."""
    instance, old, new = exp3_configurations
    return instance, plan_migration(instance, old, new), plan_migration(instance, None, new)


def _a_plan_with_launches_and_returns(wide_instance, random_migration):
    rng = np.random.default_rng(31)
    for _ in range(1000):
        old, new, depot = random_migration(rng)
        if old is None or len(old.relays) == len(new.relays) or len(new.relays) == 0:
            continue
        plan = plan_migration(wide_instance, old, new, depot=depot)
        if plan.colouring.colours >= 3:
            return plan
    raise AssertionError("no random plan with launches or returns and 3 layers")


def assert_round_trip(plan, path):
    """The file read back says what the plan says: trajectories exactly, the rest in value."""
    write_plan(plan, path)
    text = path.read_text(encoding="utf-8")
    json.loads(text, parse_constant=lambda name: pytest.fail(f"{name} in the plan file"))
    read = read_plan(path)
    assert read.instance == plan.instance and read.makespan_s == plan.makespan
    assert [(p.name, p.start_s, p.end_s) for p in read.phases] == plan.phases
    read_trajectories = trajectories(read)
    assert list(read_trajectories) == [leg.move.vehicle for leg in plan.legs]
    for leg, vehicle in zip(plan.legs, read.vehicles, strict=True):
        move = leg.move
        assert np.array_equal(read_trajectories[move.vehicle], leg.trajectory)
        assert (vehicle.role, vehicle.from_id, vehicle.to_id) == (
            move.role,
            move.from_id,
            move.to_id,
        )
        assert (vehicle.start.x, vehicle.start.y, vehicle.start.on_ground) == (
            *move.start,
            move.start_on_ground,
        )
        assert (vehicle.end.x, vehicle.end.y, vehicle.end.on_ground) == (
            *move.end,
            move.end_on_ground,
        )
        assert (vehicle.layer, vehicle.layer_altitude_m) == (leg.layer, leg.layer_altitude)
        assert vehicle.distance_m == move.length
        assert math.radians(vehicle.yaw_start_deg) == pytest.approx(move.yaw_start, abs=1e-12)
        assert math.radians(vehicle.yaw_end_deg) == pytest.approx(move.yaw_end, abs=1e-12)
    assert read.matching["bottleneck_m"] == plan.moves.matching.bottleneck
    assert read.colouring["colours"] == plan.colouring.colours
    assert read.colouring["layers"] == plan.layers_used
    assert read.safety["violations"] == []
    assert read.safety["altitude_error_m"] == plan.safety.altitude_error
    error = read.safety["altitude_error_m"]
    report = check_separation(read_trajectories, plan.safety.safety, altitude_error=error)
    assert report.safe
    if math.isfinite(plan.safety.min_separation):
        assert read.safety["min_separation_m"] == plan.safety.min_separation
        assert report.min_separation == plan.safety.min_separation
    else:
        assert read.safety["min_separation_m"] is None
    write_plan(plan, path)
    assert path.read_text(encoding="utf-8") == text  # deterministic


def test_exp3_plans_survive_a_round_trip(exp3_plans, tmp_path):
    """exp3's migration and from-ground plans read back with identical trajectories."""
    _, migration, ground = exp3_plans
    assert_round_trip(migration, tmp_path / "migration.json")
    assert_round_trip(ground, tmp_path / "ground.json")


def test_a_plan_with_launches_returns_and_layers_survives_a_round_trip(
    wide_instance, random_migration, tmp_path
):
    """A random plan with launches or returns, another depot and >= 3 layers reads back intact."""
    plan = _a_plan_with_launches_and_returns(wide_instance, random_migration)
    assert any(m.start_on_ground or m.end_on_ground for m in plan.moves.relay_moves)
    assert_round_trip(plan, tmp_path / "random.json")


def test_a_plan_of_the_gs_alone_has_no_separation_to_report(paper_instances, tmp_path):
    """Only the GS: no pair, so the file says null (not Infinity) and still reads back."""
    alone = Configuration(default_ground_station(), (), (), {})
    plan = plan_migration(paper_instances["exp3-after"], alone, alone)
    assert len(plan.legs) == 1 and plan.safety.min_separation == math.inf
    assert_round_trip(plan, tmp_path / "alone.json")


def _leftovers(folder, name):
    return sorted(p.name for p in folder.iterdir() if p.name != name)


def test_writing_into_a_missing_directory_is_refused(exp3_plans, tmp_path):
    """A plan to nowhere: InputError naming the directory; nothing is created."""
    _, plan, _ = exp3_plans
    target = tmp_path / "missing" / "plan.json"
    with pytest.raises(InputError, match="does not exist"):
        write_plan(plan, target)
    assert not target.parent.exists()


def test_a_write_interrupted_at_the_rename_keeps_the_previous_file(
    exp3_plans, tmp_path, monkeypatch
):
    """os.replace failing (disk full, crash): the old plan stays, no temporary file is left."""
    _, plan, _ = exp3_plans
    target = tmp_path / "plan.json"
    target.write_text("previous", encoding="utf-8")

    def fail(*_):
        raise OSError("simulated failure")

    monkeypatch.setattr("skyhaul_opt.safe_output.os.replace", fail)
    with pytest.raises(OSError, match="simulated"):
        write_plan(plan, target)
    assert target.read_text(encoding="utf-8") == "previous"
    assert _leftovers(tmp_path, "plan.json") == []


def test_an_unserialisable_plan_writes_nothing(exp3_plans, tmp_path):
    """A NaN in the plan: refused by the JSON writer; the old file stays, no temporary is left."""
    _, plan, _ = exp3_plans
    target = tmp_path / "plan.json"
    target.write_text("previous", encoding="utf-8")
    with pytest.raises(ValueError, match="JSON"):
        write_plan(dataclasses.replace(plan, operating_altitude=math.nan), target)
    assert target.read_text(encoding="utf-8") == "previous"
    assert _leftovers(tmp_path, "plan.json") == []


def test_every_broken_file_has_an_expectation():
    """The broken-file folder and the table above list the same files."""
    on_disk = {p.stem for p in BROKEN.glob("*.json")}
    assert on_disk == set(REJECTED)


@pytest.mark.parametrize(("name", "field"), broken_cases())
def test_read_plan_refuses_a_broken_file_in_one_line(name, field):
    """read_plan: InputError naming the file and the field, in one line."""
    with pytest.raises(InputError) as caught:
        read_plan(BROKEN / f"{name}.json")
    error = caught.value
    assert error.source == f"{name}.json"
    assert error.path.startswith(field)
    assert "\n" not in str(error)
    assert str(error).startswith(f"{name}.json: {field}")
    if not field:
        assert "invalid JSON at line" in str(error)


@pytest.mark.parametrize(("name", "field"), broken_cases())
def test_export_mission_refuses_a_broken_file_and_writes_nothing(name, field, tmp_path, capsys):
    """export-mission (in process): exit 2, one line naming the file and field, no output."""
    out = tmp_path / "out"
    code = main(
        ["export-mission", str(EXP3_AFTER), str(BROKEN / f"{name}.json"), "--out", str(out)]
    )
    stderr = capsys.readouterr().err.strip()
    assert code == 2, stderr
    assert len(stderr.splitlines()) == 1
    assert f"{name}.json" in stderr and f": {field}" in stderr
    assert not out.exists()


def test_the_skyhaul_executable_refuses_a_non_monotone_plan(skyhaul, tmp_path):
    """Real executable: exit 2, one stderr line naming file and field, no traceback or output."""
    out = tmp_path / "out"
    result = skyhaul("export-mission", EXP3_AFTER, BROKEN / "non-monotone-time.json", "--out", out)
    assert result.returncode == 2
    assert result.stderr.strip() == (
        "non-monotone-time.json: vehicles[0].trajectory: trajectory times must not decrease"
        " (row 2: 5.0 after 77.0)"
    )
    assert not out.exists()


def test_the_skyhaul_executable_refuses_duplicate_vehicle_ids(skyhaul, tmp_path):
    """Real executable on two vehicles named APP1: a one-line error and exit 2, no traceback."""
    out = tmp_path / "out"
    result = skyhaul(
        "export-mission", EXP3_AFTER, BROKEN / "duplicate-vehicle-id.json", "--out", out
    )
    assert "Traceback" not in result.stderr
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1
    assert not out.exists()
