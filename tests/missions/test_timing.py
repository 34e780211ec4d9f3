"""Missions that stay safe when the autopilot flies at its defaults, starts late, or fails safe.

The files are re-flown here by an independent flyer (its own reading of the items and of the
firmware defaults, from the firmware sources cited in ``skyhaul_opt/missions/autopilot.py``)
and checked with the safety checker; the export's own checks are not trusted for this.
"""

from __future__ import annotations

import itertools
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from pyproj import Geod

import skyhaul_opt as sk
from skyhaul_opt.errors import InputError
from skyhaul_opt.migration.safety import check_separation
from skyhaul_opt.missions import MissionOptions, export_missions
from skyhaul_opt.missions.autopilot import ARDUCOPTER, PX4, plan_model, read_vehicle_params
from skyhaul_opt.missions.export import UnsafeExportError
from skyhaul_opt.missions.strict import parse_plan, parse_rally

# firmware defaults, as the independent flyer reads them (m/s, m, s)
DEFAULTS = {
    "ardupilot": {"climb": 2.5, "descent": 1.5, "takeoff": 2.5, "ramp": 2.0, "radius": 2.0},
    "px4": {"climb": 3.0, "descent": 1.5, "takeoff": 1.5, "ramp": 3.0, "radius": 10.0},
}
SKEWS = (0.0, 1.0, 2.0, 3.0, 4.0, 5.0)
ROOT = Path(__file__).resolve().parents[2]
# one worker runs this file, so the session's exports (default_export) are made once
pytestmark = pytest.mark.xdist_group("mission-exports")


def _local(origin, lat, lon):
    azimuth, _, dist = Geod(ellps="WGS84").inv(origin.lon, origin.lat, lon, lat)
    return dist * math.sin(math.radians(azimuth)), dist * math.cos(math.radians(azimuth))


def refly(items, firmware, origin, start, skew):
    """``(t, x, y, z)`` rows of a vehicle flying ``items`` at its firmware's defaults.

    Speeds: DO_CHANGE_SPEED type 1 sets the horizontal speed on both firmwares; types 2 and 3
    the climb and descent speeds on ArduCopter only (PX4 reads every type as horizontal).
    A waypoint counts as reached within the acceptance radius (PX4: the item's param2 if set),
    its hold starts then; take-offs climb at the firmware's take-off speed after its ramp.
    """
    spec = DEFAULTS[firmware]
    speed = 10.0 if firmware == "ardupilot" else 5.0  # WPNAV_SPEED, MPC_XY_CRUISE
    up, down = spec["climb"], spec["descent"]
    t, here = skew, np.array(start, dtype=float)
    rows = [(t, *here)]
    for item in items:
        if item.command == 178:
            kind, value = round(item.params[0]), item.params[1]
            if firmware == "ardupilot" and kind == 2:
                up = value
            elif firmware == "ardupilot" and kind == 3:
                down = value
            else:
                speed = value
            continue
        if item.command not in (16, 17, 21, 22):
            continue
        east, north = _local(origin, item.x, item.y)
        z = 0.0 if item.command == 21 else item.z  # every home is at the origin here
        if item.command == 22:
            height = z - here[2]
            if height > 0:
                if firmware == "px4":
                    ramp = spec["takeoff"] * spec["ramp"] / 2
                    t += (
                        math.sqrt(2 * height * spec["ramp"] / spec["takeoff"])
                        if height <= ramp
                        else spec["ramp"] + (height - ramp) / spec["takeoff"]
                    )
                else:
                    t += spec["ramp"] + height / spec["takeoff"]
                here = np.array([here[0], here[1], z])
                rows.append((t, *here))
            continue
        target = np.array([east, north, z])
        horizontal = float(np.hypot(*(target - here)[:2]))
        rate = up if target[2] > here[2] else down
        total = max(horizontal / speed, abs(target[2] - here[2]) / rate)
        if item.command != 16:
            t += total
            here = target
            rows.append((t, *here))
            continue
        radius = item.params[1] if firmware == "px4" and item.params[1] > 0 else spec["radius"]
        reached = max(max(horizontal - radius, 0.0) / speed, abs(target[2] - here[2]) / rate)
        leave = t + reached + item.params[0]
        if leave >= t + total:
            rows.append((t + total, *target))
            here = target
        else:
            here = here + (leave - t) / total * (target - here)
        t = leave
        rows.append((t, *here))
    return np.array(rows)


def _reflown(export, plan, instance, firmware, skews):
    """Re-fly every file with every vehicle on time, and each one late by each skew."""
    by_id = {v.id: v for v in plan.vehicles}
    items, starts = {}, {}
    for mission, text in zip(export.missions, export.files.values(), strict=True):
        items[mission.vehicle] = parse_plan(text, mission.vehicle)[0]
        vehicle = by_id[mission.vehicle]
        z = 0.0 if vehicle.start.on_ground else plan.operating_altitude_m
        starts[mission.vehicle] = (vehicle.start.x, vehicle.start.y, z)
    origin = instance.origin

    def fly(vehicle, skew):
        return refly(items[vehicle], firmware, origin, starts[vehicle], skew)

    base = {v: fly(v, 0.0) for v in items}
    yield "on time", base, None
    for vehicle, skew in itertools.product(items, skews):
        if skew > 0:
            yield f"{vehicle} {skew:g} s late", {**base, vehicle: fly(vehicle, skew)}, vehicle


@pytest.mark.parametrize("firmware", ["ardupilot", "px4"])
def test_files_flown_at_firmware_defaults_with_start_skews_keep_the_safety_distance(
    timing_plans, default_export, firmware
):
    """Every file re-flown at the firmware's defaults keeps the safety distance plus the margin.

    exp3 and two 61-66 vehicle plans, both firmwares, on time and with any one vehicle 1-5 s
    late; every vehicle may be up to ``altitude.error_m`` (2 m) above or below where it flies.
    """
    for name, (instance, plan) in timing_plans.items():
        assert instance.altitude.error == 2.0
        export = default_export(name, firmware)
        safety, error = instance.flight.safety_distance, instance.altitude.error
        for case, flown, late in _reflown(export, plan, instance, firmware, SKEWS):
            report = check_separation(flown, safety, involving=late, altitude_error=error)
            assert report.safe, f"{name}, {firmware}, {case}: {report.violations[:1]}"


def test_an_export_that_cannot_be_made_safe_is_refused_with_why(paradise_plans):
    """A 2 s margin against start skews up to 8 s on a 61-vehicle launch loses separation.

    The export is refused (exit 4 class) with the case, the vehicles, the distance counted
    with the altitude error, and what to change; the default margin (computed from skew and
    speeds) exports the same plan.
    """
    instance, plan = paradise_plans["paradise-10 launch"]
    tight = MissionOptions("px4", margin_s=2.0, max_start_skew_s=8.0)
    with pytest.raises(UnsafeExportError) as refused:
        export_missions(instance, plan, "plan", tight)
    message = str(refused.value)
    assert UnsafeExportError.exit_code == 4
    assert "s late" in message and "m apart (each up to 2 m off its altitude)" in message
    assert "start every mission within" in message and "nothing written" in message
    export = export_missions(instance, plan, "plan", MissionOptions("px4", max_start_skew_s=8.0))
    assert export.manifest["sync"]["margin_s"] > 2.0


@pytest.mark.parametrize("firmware", ["ardupilot", "px4"])
def test_rally_points_are_present_deconflicted_and_on_each_vehicles_layer(
    timing_plans, default_export, firmware
):
    """One rally point per .plan, pairwise more than the safety distance apart horizontally.

    Each is at the vehicle's layer altitude (above its home) and listed in the manifest too.
    """
    for name, (instance, plan) in timing_plans.items():
        export = default_export(name, firmware)
        layers = {v.id: v.layer_altitude_m for v in plan.vehicles}
        points = {}
        for mission, (name, text) in zip(export.missions, export.files.items(), strict=True):
            (point,) = parse_rally(text, name)
            lift = mission.home.amsl - instance.origin.amsl
            assert point[2] + lift == pytest.approx(layers[mission.vehicle], abs=1e-6)
            points[mission.vehicle] = _local(instance.origin, point[0], point[1])
        for a, b in itertools.combinations(points, 2):
            gap = math.dist(points[a], points[b])
            assert gap > instance.flight.safety_distance, (a, b, gap)
        listed = {v["id"]: v["rally"] for v in export.manifest["vehicles"]}
        assert all(listed[v] is not None for v in points)


def test_px4_waypoints_carry_the_acceptance_radius_and_no_vertical_speed_items(
    exp3, default_export
):
    """Speed and acceptance items follow what each firmware reads.

    PX4: every waypoint's param2 is 2 m, DO_CHANGE_SPEED only of type 1 (PX4 reads every
    type as horizontal); ArduCopter: types 1, 2 and 3, waypoint param2 left 0 (Copter ignores it).
    """
    instance = exp3[0]
    px4 = default_export("exp3 migration", "px4")
    ardupilot = default_export("exp3 migration", "ardupilot")
    for text in px4.files.values():
        items = parse_plan(text, "px4")[0]
        assert all(i.params[1] == 2.0 for i in items if i.command == 16)
        assert [round(i.params[0]) for i in items if i.command == 178] == [1]
    for text in ardupilot.files.values():
        items = parse_plan(text, "ardupilot")[0]
        assert all(i.params[1] == 0.0 for i in items if i.command == 16)
        speeds = {round(i.params[0]): i.params[1] for i in items if i.command == 178}
        assert speeds == {
            1: instance.flight.horizontal_speed,
            2: instance.flight.climb_rate,
            3: instance.flight.climb_rate,
        }


PARAMETERS = {
    "ardupilot": {
        "WPNAV_SPEED",
        "WPNAV_SPEED_UP",
        "WPNAV_SPEED_DN",
        "WPNAV_RADIUS",
        "TKOFF_SLEW_TIME",
        "WP_YAW_BEHAVIOR",
        "RALLY_INCL_HOME",
        "RALLY_LIMIT_KM",
        "RTL_ALT",
        "FENCE_ALT_MAX",
        "FENCE_RADIUS",
    },
    "px4": {
        "MPC_XY_CRUISE",
        "MPC_Z_V_AUTO_UP",
        "MPC_Z_V_AUTO_DN",
        "MPC_TKO_SPEED",
        "MPC_TKO_RAMP_T",
        "NAV_ACC_RAD",
        "RTL_TYPE",
        "RTL_RETURN_ALT",
        "GF_MAX_HOR_DIST",
        "GF_MAX_VER_DIST",
    },
}
MAVLINK_NAMES = {"DO_CHANGE_SPEED", "CONDITION_YAW", "NAV_DELAY", "SYSTEM_TIME"}


@pytest.mark.parametrize("firmware", ["ardupilot", "px4"])
def test_the_manifest_names_only_parameters_of_its_firmware(timing_plans, default_export, firmware):
    """The manifest names no parameter of the other firmware.

    Every parameter-like name in its notes, warnings and speeds belongs to the target firmware
    (or is a MAVLink command or message).
    """
    other = "px4" if firmware == "ardupilot" else "ardupilot"
    for name in timing_plans:
        manifest = default_export(name, firmware).manifest
        text = json.dumps([manifest["notes"], manifest["warnings"], manifest["flown_at"]])
        names = set(re.findall(r"\b[A-Z][A-Z0-9]*(?:_[A-Z0-9]+)+\b", text))
        assert names <= PARAMETERS[firmware] | MAVLINK_NAMES, names - PARAMETERS[firmware]
        assert not names & PARAMETERS[other]


def test_utc_manifests_carry_the_checklist_and_hold_ones_none(exp3, default_export):
    """``sync="utc"``: the checklist (GPS time valid on every vehicle, the watchdog); hold: none."""
    import datetime as dt

    instance, plan, _ = exp3
    start = dt.datetime(2030, 1, 1, 10, 0, 0, tzinfo=dt.UTC)
    utc = export_missions(instance, plan, "wpl", MissionOptions("ardupilot", "utc", start))
    checklist = " ".join(utc.manifest["sync"]["checklist"])
    assert "GPS time" in checklist and "Watchdog" in checklist
    hold = default_export("exp3 migration", "ardupilot")
    assert hold.manifest["sync"]["checklist"] == [] and hold.manifest["sync"]["method"] == "hold"


def test_vehicle_parameters_are_read_from_parm_params_and_json(tmp_path):
    """.parm (ArduPilot, cm/s), QGC .params (PX4, m/s) and JSON set the model.

    Unknown parameters are ignored; a bad value is one error naming the file and the parameter.
    """
    (tmp_path / "copter.parm").write_text("# comment\nWPNAV_SPEED_DN,300\nSOMETHING_ELSE 4\n")
    copter = read_vehicle_params(tmp_path / "copter.parm", "ardupilot")
    assert copter.descent_mps == pytest.approx(3.0) and copter.climb_mps == ARDUCOPTER.climb_mps
    assert "copter.parm" in copter.sources["descent_mps"]
    (tmp_path / "px4.params").write_text("1\t1\tMPC_Z_V_AUTO_DN\t2.0\t9\n1\t1\tNAV_ACC_RAD\t3\t9\n")
    px4 = read_vehicle_params(tmp_path / "px4.params", "px4")
    assert (px4.descent_mps, px4.acceptance_m, px4.climb_mps) == (2.0, 3.0, PX4.climb_mps)
    (tmp_path / "v.json").write_text(json.dumps({"MPC_TKO_SPEED": 2.5}))
    assert read_vehicle_params(tmp_path / "v.json", "px4").takeoff_mps == 2.5
    (tmp_path / "bad.parm").write_text("WPNAV_SPEED_UP,fast\n")
    with pytest.raises(InputError, match=r"bad\.parm: WPNAV_SPEED_UP: must be a number"):
        read_vehicle_params(tmp_path / "bad.parm", "ardupilot")
    (tmp_path / "neg.parm").write_text("WPNAV_SPEED_UP,-5\n")
    with pytest.raises(InputError, match="WPNAV_SPEED_UP"):
        read_vehicle_params(tmp_path / "neg.parm", "ardupilot")


def test_given_parameters_change_how_the_files_are_flown_and_timed(exp3, default_export, tmp_path):
    """Given parameters change the default margin and are named in the manifest.

    PX4 with MPC_Z_V_AUTO_DN at the plan's 2 m/s gets a smaller margin than at PX4's 1.5 m/s.
    """
    instance, plan, _ = exp3
    (tmp_path / "fast.params").write_text(
        "1\t1\tMPC_Z_V_AUTO_DN\t2.0\t9\n1\t1\tMPC_TKO_SPEED\t2\t9\n"
    )
    model = read_vehicle_params(tmp_path / "fast.params", "px4")
    given = export_missions(instance, plan, "plan", MissionOptions("px4", model=model))
    default = default_export("exp3 migration", "px4")
    assert given.manifest["sync"]["margin_s"] <= default.manifest["sync"]["margin_s"]
    assert "fast.params" in given.manifest["flown_at"]["vehicle"]


def test_px4_takes_off_along_its_ramp():
    """PX4's take-off: a linear ramp to MPC_TKO_SPEED over MPC_TKO_RAMP_T, then steady."""
    ramp_height = PX4.takeoff_mps * PX4.takeoff_ramp_s / 2
    assert PX4.takeoff_seconds(ramp_height) == pytest.approx(PX4.takeoff_ramp_s)
    assert PX4.takeoff_seconds(ramp_height + 15) == pytest.approx(PX4.takeoff_ramp_s + 10)
    assert PX4.takeoff_seconds(0.0) == 0.0
    instance = sk.read_instance(ROOT / "instances" / "paper" / "exp3-after.json")
    planned = plan_model(instance, "px4")
    assert planned.takeoff_seconds(20.0) == pytest.approx(20.0 / instance.flight.climb_rate)
