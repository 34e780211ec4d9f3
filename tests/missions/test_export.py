"""Exported missions: strict format, pymavlink loading, positions, timing and safety.

Every exported file must pass the strict reader (the QGC rules of MISSIONS.md), load in
pymavlink's ``MAVWPLoader`` with every field equal to the item's to 1e-8, and put every
waypoint within 0.01 m of the planned position once converted back, here with pyproj's
geodesic solver rather than the exporter's projection. Flying the files' items at the
instance's speeds gives trajectories that the independent safety checker accepts.
"""

from __future__ import annotations

import datetime as dt
import json

import numpy as np
import pytest
from pymavlink import mavwp
from pyproj import Geod

from skyhaul_opt.migration.safety import check_separation
from skyhaul_opt.missions import MissionOptions, export_missions, parse_utc, write_export
from skyhaul_opt.missions.items import (
    CONDITION_YAW,
    NAV_DELAY,
    NAV_LAND,
    NAV_TAKEOFF,
    NAV_WAYPOINT,
    compass_heading,
)
from skyhaul_opt.missions.strict import parse_plan, parse_wpl

START = dt.datetime(2026, 12, 14, 10, 0, 0, tzinfo=dt.UTC)
COMBINATIONS = [
    ("plan", MissionOptions("ardupilot", "hold")),
    ("plan", MissionOptions("ardupilot", "utc", START)),
    ("plan", MissionOptions("px4", "hold")),
    ("wpl", MissionOptions("ardupilot", "hold")),
    ("wpl", MissionOptions("ardupilot", "utc", START)),
]
IDS = ["plan-ardupilot-hold", "plan-ardupilot-utc", "plan-px4-hold", "wpl-hold", "wpl-utc"]


def local_of(origin, lat, lon):
    """East and north (m) of a geodetic point from the origin, by the geodesic inverse."""
    azimuth, _, dist = Geod(ellps="WGS84").inv(origin.lon, origin.lat, lon, lat)
    return dist * np.sin(np.radians(azimuth)), dist * np.cos(np.radians(azimuth))


def file_items(name, text, firmware):
    """Items of an exported file through the strict reader (WPL home row dropped)."""
    if name.endswith(".waypoints"):
        return parse_wpl(text, name)[1:]
    return parse_plan(text, name)[0]


@pytest.mark.parametrize(("file_format", "options"), COMBINATIONS, ids=IDS)
@pytest.mark.parametrize("which", ["migration", "ground"])
def test_every_file_passes_the_strict_reader_and_matches_its_items(
    exp3, file_format, options, which
):
    """Strict parse of every file, and file fields equal the built items to 1e-8."""
    instance, migration, ground = exp3
    plan = migration if which == "migration" else ground
    export = export_missions(instance, plan, file_format, options)
    assert len(export.files) == len(plan.vehicles)
    for mission, (name, text) in zip(export.missions, export.files.items(), strict=True):
        parsed = file_items(name, text, options.firmware)
        assert len(parsed) == len(mission.items)
        for got, item in zip(parsed, mission.items, strict=True):
            assert (got.command, got.frame) == (item.command, item.frame)
            np.testing.assert_allclose(got.params, item.params, atol=1e-8, rtol=0)
            np.testing.assert_allclose(
                (got.x, got.y, got.z), (item.lat, item.lon, item.alt), atol=1e-8, rtol=0
            )


@pytest.mark.parametrize(("file_format", "options"), COMBINATIONS[3:], ids=IDS[3:])
def test_wpl_files_load_in_pymavlink_with_every_field_equal(exp3, tmp_path, file_format, options):
    """MAVWPLoader reads every .waypoints file; seq, frame, command, params, x, y, z agree."""
    instance, plan, _ = exp3
    export = export_missions(instance, plan, file_format, options)
    write_export(export, tmp_path)
    for mission in export.missions:
        loader = mavwp.MAVWPLoader()
        count = loader.load(str(tmp_path / f"{mission.vehicle}.waypoints"))
        assert count == len(mission.items) + 1
        home = loader.wp(0)
        assert (home.frame, home.command, home.current) == (0, NAV_WAYPOINT, 1)
        np.testing.assert_allclose(
            (home.x, home.y, home.z),
            (mission.home.lat, mission.home.lon, mission.home.amsl),
            atol=1e-8,
        )
        for seq, item in enumerate(mission.items, start=1):
            wp = loader.wp(seq)
            assert (wp.seq, wp.frame, wp.command, wp.autocontinue) == (
                seq,
                item.frame,
                item.command,
                1,
            )
            got = (wp.param1, wp.param2, wp.param3, wp.param4, wp.x, wp.y, wp.z)
            want = (*item.params, item.lat, item.lon, item.alt)
            # pymavlink keeps params as float32 in the message; lat/lon/alt as written
            np.testing.assert_allclose(got[4:], want[4:], atol=1e-8, rtol=0)
            np.testing.assert_allclose(got[:4], want[:4], rtol=1e-7, atol=1e-8)


@pytest.mark.parametrize("which", ["migration", "ground"])
def test_waypoints_are_within_a_centimetre_of_the_planned_positions(exp3, which):
    """Every positional item converts back (geodesic inverse) to a planned trajectory point."""
    instance, migration, ground = exp3
    plan = migration if which == "migration" else ground
    export = export_missions(instance, plan, "plan", MissionOptions())
    by_id = {v.id: np.array(v.trajectory) for v in plan.vehicles}
    for mission, text in zip(export.missions, export.files.values(), strict=True):
        planned = by_id[mission.vehicle][:, 1:]
        lift = mission.home.amsl - instance.origin.amsl
        points = []
        for item in parse_plan(text, "x")[0]:
            if item.command not in (NAV_WAYPOINT, NAV_TAKEOFF, NAV_LAND, 17):
                continue
            east, north = local_of(instance.origin, item.x, item.y)
            up = 0.0 if item.command == NAV_LAND else item.z + lift
            points.append((east, north, up))
            gap = np.min(np.linalg.norm(planned - np.array([east, north, up]), axis=1))
            assert gap < 0.01, f"{mission.vehicle}: item {item.seq} is {gap:.4f} m off the plan"
        # and every airborne breakpoint of the plan is flown to
        for row in planned:
            if row[2] > 0:
                gaps = np.linalg.norm(np.array(points) - row, axis=1)
                assert gaps.min() < 0.01, f"{mission.vehicle}: planned point {row} is not flown"


def fly(items, lift, origin, climb, speed):
    """The timed trajectory of a vehicle that flies the items (straight legs, holds, no delay)."""
    first = items[0]
    assert first.command == NAV_TAKEOFF
    east, north = local_of(origin, first.x, first.y)
    t, here = 0.0, np.array([east, north, 0.0])
    rows = [(t, *here)]

    def go(target):
        nonlocal t, here
        step = target - here
        horizontal, vertical = np.hypot(*step[:2]), abs(step[2])
        assert horizontal < 1e-6 or vertical < 1e-6, "the template never moves diagonally"
        t += horizontal / speed + vertical / climb
        here = target
        rows.append((t, *here))

    for item in items:
        if item.command in (NAV_WAYPOINT, NAV_TAKEOFF, NAV_LAND, 17):
            east, north = local_of(origin, item.x, item.y)
            up = 0.0 if item.command == NAV_LAND else item.z + lift
            if item.command == NAV_TAKEOFF:
                go(np.array([here[0], here[1], max(here[2], up)]))
                continue
            go(np.array([east, north, up]))
            if item.command == NAV_WAYPOINT:
                t += item.params[0]
                rows.append((t, *here))
    return np.array(rows)


@pytest.mark.parametrize("which", ["migration", "ground"])
@pytest.mark.parametrize("firmware", ["ardupilot", "px4"])
def test_flying_the_hold_synchronized_files_is_collision_free(exp3, which, firmware):
    """Missions started together and flown with their holds keep the safety distance."""
    instance, migration, ground = exp3
    plan = migration if which == "migration" else ground
    export = export_missions(instance, plan, "plan", MissionOptions(firmware, "hold"))
    flown = {}
    for mission, text in zip(export.missions, export.files.values(), strict=True):
        items = parse_plan(text, "x")[0]
        lift = mission.home.amsl - instance.origin.amsl
        flight = instance.flight
        flown[mission.vehicle] = fly(
            items, lift, instance.origin, flight.climb_rate, flight.horizontal_speed
        )
    report = check_separation(flown, instance.flight.safety_distance)
    assert report.safe, report.violations[:3]
    assert report.min_separation >= instance.flight.safety_distance - 1e-6


def test_hold_times_make_every_vehicle_leave_within_a_second_of_each_barrier(exp3):
    """With hold sync, departures from the phase waypoints fall in (B_k - 1, B_k]."""
    instance, plan, _ = exp3
    export = export_missions(instance, plan, "plan", MissionOptions("px4", "hold"))
    barriers = [b["at_s"] for b in export.manifest["sync"]["barriers"][1:]]
    for phase, end in enumerate(plan.phases[:3], start=1):
        assert barriers[phase - 1] >= end.end_s + phase * 5.0
    for mission in export.missions:
        for departure, barrier in zip(mission.departures_s, barriers, strict=False):
            assert barrier - 1.0 < departure <= barrier + 1e-9


def test_utc_barriers_are_nav_delays_to_the_barrier_times(exp3):
    """ArduPilot UTC sync: NAV_DELAY p1 = -1 and p2..p4 the UTC h, m, s of each phase's end.

    There is no barrier at the start: a vehicle whose mission starts after that time would
    wait for it until the next day.
    """
    instance, plan, _ = exp3
    export = export_missions(instance, plan, "wpl", MissionOptions("ardupilot", "utc", START))
    barriers = export.manifest["sync"]["barriers"]
    wanted = [parse_utc(b["utc"]) for b in barriers]
    assert wanted[0] == START
    for mission in export.missions:
        delays = [i for i in mission.items if i.command == NAV_DELAY]
        assert len(delays) == (3 if mission.items[-1].command != NAV_LAND else 2)
        for item, when in zip(delays, wanted[1:], strict=False):
            assert item.params == (-1.0, when.hour, when.minute, when.second)
    assert export.manifest["sync"]["method"] == "utc"


def test_headings_are_compass_degrees_of_the_planned_yaws(exp3):
    """CONDITION_YAW p1 (ArduPilot) and the loiter's p4 (PX4) are (90 - yaw) mod 360."""
    assert [compass_heading(y) for y in (90, 0, 180, -90, 450, 89.5)] == [0, 90, 270, 180, 0, 0.5]
    instance, plan, _ = exp3
    ardupilot = export_missions(instance, plan, "plan", MissionOptions("ardupilot"))
    px4 = export_missions(instance, plan, "plan", MissionOptions("px4"))
    for vehicle, a, p in zip(plan.vehicles, ardupilot.missions, px4.missions, strict=True):
        heading = pytest.approx(compass_heading(vehicle.yaw_end_deg), abs=1e-8)
        assert [i.params[0] for i in a.items if i.command == CONDITION_YAW] == [heading]
        assert not [i for i in p.items if i.command == CONDITION_YAW]
        assert p.items[-1].params[3] == heading


def test_takeoff_is_first_and_positions_use_frame_3(exp3):
    """Each mission starts with NAV_TAKEOFF; positional items are frame 3, the rest frame 2."""
    instance, migration, ground = exp3
    for plan in (migration, ground):
        for mission in export_missions(instance, plan).missions:
            assert mission.items[0].command == NAV_TAKEOFF
            for item in mission.items:
                assert item.frame == (3 if item.local is not None else 2)


def test_launches_take_off_at_their_depot_slot_and_home_there(exp3):
    """In a from-ground plan, each vehicle's home and take-off point is its start slot."""
    instance, _, ground = exp3
    export = export_missions(instance, ground)
    for vehicle, mission in zip(ground.vehicles, export.missions, strict=True):
        assert vehicle.start.on_ground
        assert mission.home_local == pytest.approx((vehicle.start.x, vehicle.start.y))
        assert mission.items[0].local[:2] == pytest.approx((vehicle.start.x, vehicle.start.y))


def test_written_files_equal_the_rendered_text_and_the_manifest_lists_them(exp3, tmp_path):
    """write_export writes exactly the rendered files plus missions.json naming each one."""
    instance, plan, _ = exp3
    export = export_missions(instance, plan)
    paths = write_export(export, tmp_path / "out")
    assert sorted(p.name for p in paths) == sorted([*export.files, "missions.json"])
    for name, text in export.files.items():
        assert (tmp_path / "out" / name).read_text() == text
    manifest = json.loads((tmp_path / "out" / "missions.json").read_text())
    assert [v["file"] for v in manifest["vehicles"]] == list(export.files)
    assert len(set(export.files)) == len(plan.vehicles)
    assert manifest["sync"]["method"] == "hold"
    assert not list((tmp_path / "out").glob("*.tmp*"))
