"""Export refuses what cannot be flown safely: one-line errors, and nothing written."""

from __future__ import annotations

import dataclasses
import datetime as dt
from pathlib import Path

import pytest

from skyhaul_opt.cli import main
from skyhaul_opt.errors import InputError
from skyhaul_opt.instance.geodesy import LocalFrame
from skyhaul_opt.migration import plan_migration
from skyhaul_opt.migration.plan_file import PlanFile, plan_document
from skyhaul_opt.missions import Home, MissionOptions, export_missions, write_export
from skyhaul_opt.missions.export import UnsafeExportError
from skyhaul_opt.missions.items import NAV_DELAY, NAV_WAYPOINT

PAPER = Path(__file__).resolve().parents[2] / "instances" / "paper"
START = dt.datetime(2026, 12, 14, 10, 0, 0, tzinfo=dt.UTC)


def relay_id(plan):
    """The id of the plan's (only) relay."""
    return next(v.id for v in plan.vehicles if v.role == "relay")


@pytest.mark.parametrize("margin", [0.0, 4.9, float("nan")])
def test_a_fence_margin_below_gnss_error_is_refused(exp3, margin):
    """A fence margin under 5 m is an input error.

    Before, 0 gave the GS, which never leaves home, a fence of radius 0 that the strict
    read-back refused: exit 4 (found by the fuzz benchmark).
    """
    instance, plan, _ = exp3
    with pytest.raises(InputError) as caught:
        export_missions(instance, plan, "plan", MissionOptions(), fence_margin_m=margin)
    assert caught.value.path == "fence_margin_m"


@pytest.mark.parametrize(
    ("file_format", "options", "field"),
    [
        ("wpl", MissionOptions("px4"), "file_format"),
        ("plan", MissionOptions("px4", "utc", START), "sync"),
        ("plan", MissionOptions("ardupilot", "utc"), "start_utc"),
        ("plan", MissionOptions("ardupilot", "hold", margin_s=1.0), "margin_s"),
        ("plan", MissionOptions("ardupilot", "hold", margin_s=float("nan")), "margin_s"),
        ("plan", MissionOptions(homes={"nobody": Home(40, -74, 0)}), "homes"),
    ],
)
def test_combinations_the_autopilots_cannot_fly_are_refused(exp3, file_format, options, field):
    """PX4 with WPL or UTC delays, UTC without a start, a short margin, an unknown home."""
    instance, plan, _ = exp3
    with pytest.raises(InputError) as caught:
        export_missions(instance, plan, file_format, options)
    assert caught.value.path == field
    assert "\n" not in str(caught.value)


def test_an_instance_without_origin_is_refused_by_name(exp3):
    """Mission export needs the GS's geodetic origin; the error names the field."""
    instance, plan, _ = exp3
    bare = dataclasses.replace(instance, origin=None)
    with pytest.raises(InputError, match="origin: mission export needs"):
        export_missions(bare, plan)


def test_a_plan_for_another_instance_is_refused(exp3):
    """The plan records its instance's name; exporting it with another instance fails."""
    instance, plan, _ = exp3
    other = dataclasses.replace(instance, name="someone-else")
    with pytest.raises(InputError, match="the plan is for instance 'exp3-after'"):
        export_missions(other, plan)


def test_a_low_home_pushes_the_relative_altitude_over_the_ceiling(exp3):
    """A home 70 m below the origin makes the 70 m layer 140 m above home: refused."""
    instance, plan, _ = exp3
    relay = relay_id(plan)
    home = Home(instance.origin.lat, instance.origin.lon, instance.origin.amsl - 70.0)
    with pytest.raises(InputError, match="above home is above the ceiling 120 m"):
        export_missions(instance, plan, options=MissionOptions(homes={relay: home}))


def test_a_high_home_pushes_the_relative_altitude_under_the_floor(exp3):
    """A home 40 m above the origin leaves the 60 m operating altitude 20 m above it: refused."""
    instance, plan, _ = exp3
    relay = relay_id(plan)
    home = Home(instance.origin.lat, instance.origin.lon, instance.origin.amsl + 40.0)
    with pytest.raises(InputError, match="below the floor 30 m"):
        export_missions(instance, plan, options=MissionOptions(homes={relay: home}))


def test_a_corrected_home_lowers_every_relative_altitude_by_its_elevation(exp3):
    """With a home 10 m higher than the origin, frame-3 altitudes are 10 m lower."""
    instance, plan, _ = exp3
    relay = relay_id(plan)
    home = Home(instance.origin.lat, instance.origin.lon, instance.origin.amsl + 10.0)
    plain = export_missions(instance, plan).missions
    lifted = export_missions(instance, plan, options=MissionOptions(homes={relay: home})).missions
    a = next(m for m in plain if m.vehicle == relay)
    b = next(m for m in lifted if m.vehicle == relay)
    for x, y in zip(a.items, b.items, strict=True):
        if x.local is not None:
            assert y.alt == pytest.approx(x.alt - 10.0)


def test_fence_defaults_are_warned_about(exp3, exp3_configurations):
    """Beyond ArduCopter's default FENCE_RADIUS (300 m) or FENCE_ALT_MAX (100 m): a warning."""
    instance, plan, _ = exp3
    export = export_missions(instance, plan)
    assert [w for w in export.warnings if "FENCE_RADIUS" in w]  # the apps fly 360 m out
    assert not [w for w in export.warnings if "FENCE_ALT_MAX" in w]
    assert export.manifest["warnings"] == export.warnings
    after, old, new = exp3_configurations
    high = dataclasses.replace(after, altitude=dataclasses.replace(after.altitude, operating=95.0))
    document = plan_document(plan_migration(high, old, new))
    export = export_missions(high, PlanFile.model_validate(document))
    assert [w for w in export.warnings if "FENCE_ALT_MAX" in w]  # the relay's layer is 105 m


def test_a_tampered_unsafe_plan_is_refused_and_nothing_is_written(exp3, tmp_path, capsys):
    """An app flying the relay's whole leg (a consistent but unsafe plan) fails the re-check.

    The file passes read_plan (start, end, layer and trajectory agree), so it is the safety
    re-check that refuses it: exit 4 and no file written.
    """
    instance, plan, _ = exp3
    broken = plan.model_copy(deep=True)
    relay = next(v for v in broken.vehicles if v.role == "relay")
    app = next(v for v in broken.vehicles if v.role == "application")
    app.start, app.end = relay.start.model_copy(), relay.end.model_copy()
    app.layer, app.layer_altitude_m = relay.layer, relay.layer_altitude_m
    app.distance_m = relay.distance_m
    app.trajectory = [list(row) for row in relay.trajectory]
    with pytest.raises(UnsafeExportError, match="nothing written"):
        export_missions(instance, broken)
    path = tmp_path / "plan.json"
    path.write_text(broken.model_dump_json())
    out = tmp_path / "out"
    code = main(["export-mission", str(PAPER / "exp3-after.json"), str(path), "--out", str(out)])
    assert code == 4
    assert not out.exists()
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "come 0.00 m apart" in err


@pytest.mark.parametrize("file_format", ["wpl", "plan"])
def test_a_file_that_does_not_read_back_as_built_is_refused(exp3, monkeypatch, file_format):
    """A writer that alters one coordinate (still a valid file) is caught by the read-back."""
    from skyhaul_opt.missions import export as export_module

    instance, plan, _ = exp3
    if file_format == "wpl":
        honest = export_module.wpl_text

        def shifted(mission):
            lines = honest(mission).splitlines(keepends=True)
            fields = lines[2].split("\t")  # the takeoff row
            fields[8] = f"{float(fields[8]) + 1e-6:.8f}"  # about 11 cm north
            lines[2] = "\t".join(fields)
            return "".join(lines)

        monkeypatch.setattr(export_module, "wpl_text", shifted)
    else:
        honest = export_module.plan_document

        def shifted(*args, **kwargs):
            document = honest(*args, **kwargs)
            document["mission"]["items"][0]["params"][6] += 0.5
            return document

        monkeypatch.setattr(export_module, "plan_document", shifted)
    with pytest.raises(UnsafeExportError, match="reads back"):
        export_missions(instance, plan, file_format, MissionOptions())


def test_files_that_fly_other_than_the_trajectories_are_refused(exp3):
    """A plan whose GS is put on layer 1 (trajectory left at 60 m) passes read_plan's checks.

    Its files make the GS climb to 70 m over the origin, where R1 crosses: flying the files as
    written (not the plan's trajectories) finds it, and nothing is exported.
    """
    instance, plan, _ = exp3
    edited = plan.model_copy(deep=True)
    gs = next(v for v in edited.vehicles if v.role == "gs")
    relay = next(v for v in edited.vehicles if v.role == "relay")
    gs.layer, gs.layer_altitude_m = relay.layer, relay.layer_altitude_m
    with pytest.raises(UnsafeExportError, match="flying the files at the plan's speeds, GS and R1"):
        export_missions(instance, edited)


def test_a_lower_home_that_makes_a_launch_climb_longer_than_its_phase_is_refused(exp3):
    """A launched vehicle 30 m below the origin climbs 30 m more than planned: one-line error."""
    instance, _, ground = exp3
    vehicle = next(v for v in ground.vehicles if v.start.on_ground and v.role == "relay")
    frame = LocalFrame(instance.origin)
    lat, lon = frame.to_geodetic(vehicle.start.x, vehicle.start.y)
    home = Home(float(lat), float(lon), instance.origin.amsl - 30.0)
    with pytest.raises(InputError, match=rf"phases\[0\].*{vehicle.id} needs"):
        export_missions(instance, ground, options=MissionOptions(homes={vehicle.id: home}))


def test_a_home_away_from_a_launch_slot_is_refused(exp3):
    """A vehicle taking off from the ground takes off at its home: it must be its depot slot."""
    instance, _, ground = exp3
    vehicle = next(v for v in ground.vehicles if v.start.on_ground and v.role == "application")
    home = Home(instance.origin.lat, instance.origin.lon, instance.origin.amsl)
    with pytest.raises(InputError, match=f"{vehicle.id} takes off from its depot slot"):
        export_missions(instance, ground, options=MissionOptions(homes={vehicle.id: home}))


def test_launches_have_no_start_barrier_and_every_utc_barrier_is_met(exp3):
    """UTC sync: a launch climbs as its mission starts (no start NAV_DELAY that could pass).

    The manifest's departures are the barrier times, and flying the files with their delays
    meets every barrier (the export would refuse otherwise).
    """
    instance, _, ground = exp3
    export = export_missions(instance, ground, "wpl", MissionOptions("ardupilot", "utc", START))
    barriers = [b["at_s"] for b in export.manifest["sync"]["barriers"]]
    by_id = {v.id: v for v in ground.vehicles}
    for mission in export.missions:
        commands = [item.command for item in mission.items]
        first_delay = commands.index(NAV_DELAY)
        first_waypoint = commands.index(NAV_WAYPOINT)
        if by_id[mission.vehicle].start.on_ground:
            assert first_waypoint < first_delay, mission.vehicle
        else:
            assert first_delay < first_waypoint, mission.vehicle
        landing = by_id[mission.vehicle].end.on_ground
        expected = barriers[1:3] if landing else barriers[1:4]
        assert mission.departures_s[: len(expected)] == pytest.approx(expected)


def test_an_export_into_a_folder_of_another_export_is_refused(exp3, tmp_path):
    """Files of another export would sit beside the new manifest: refused; the same is fine."""
    instance, plan, ground = exp3
    write_export(export_missions(instance, ground), tmp_path)
    write_export(export_missions(instance, ground), tmp_path)  # the same files again: fine
    (tmp_path / "R9.plan").write_text("{}")
    with pytest.raises(InputError, match="mission files of another export"):
        write_export(export_missions(instance, plan), tmp_path)
