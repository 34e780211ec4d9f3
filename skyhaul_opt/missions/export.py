"""Export a migration plan as one mission file per vehicle, plus a manifest.

Steps: re-check the plan's safety (the plan file may have been edited since it was written),
check its timing against the instance's speeds, build every vehicle's items, check altitudes
against the floor and ceiling (an error) and the autopilots' fence defaults (a warning), render
the files and read every one back through the strict parser; :mod:`.write` then writes them,
each atomically, with ``missions.json`` last. Nothing is written when any check fails.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal, cast

from skyhaul_opt.errors import InputError, SkyhaulError
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.migration.plan_file import PlanFile
from skyhaul_opt.migration.safety import check_separation
from skyhaul_opt.missions.build import (
    MissionOptions,
    VehicleMission,
    barriers,
    check_plan_timing,
    vehicle_mission,
)
from skyhaul_opt.missions.flight import LateAtBarrierError, flown_trajectory
from skyhaul_opt.missions.geodesy import LocalFrame
from skyhaul_opt.missions.items import NAV_LAND, NAV_TAKEOFF
from skyhaul_opt.missions.qgc_plan import plan_document, plan_text
from skyhaul_opt.missions.strict import ParsedItem, parse_plan, parse_wpl
from skyhaul_opt.missions.wpl import wpl_text

# ArduCopter defaults: FENCE_ALT_MAX 100 m, FENCE_RADIUS 300 m (active once the fence is enabled)
FENCE_ALT_MAX_DEFAULT_M = 100.0
FENCE_RADIUS_DEFAULT_M = 300.0
ALTITUDE_TOLERANCE_M = 1e-6
ROUND_TRIP_TOLERANCE = 1e-8
HOME_TOLERANCE_M = 1.0

FileFormat = Literal["plan", "wpl"]
SUFFIX = {"plan": ".plan", "wpl": ".waypoints"}
SYNC_DESCRIPTION = {
    "utc": "NAV_DELAY to absolute UTC times (ArduPilot): every vehicle waits for the clock at"
    " each barrier. A vehicle that reaches a barrier after its time waits until the same time"
    " the next day: abort it and re-plan.",
    "hold": "computed hold times: start every mission at the same moment; each waypoint's hold"
    " makes the vehicle leave when the phase's slowest vehicle is due.",
}


class UnsafeExportError(SkyhaulError):
    """The plan to export is unsafe or inconsistent: nothing is written."""

    exit_code = 4


@dataclass
class Export:
    """What an export produced."""

    missions: list[VehicleMission]
    files: dict[str, str]  # file name -> text
    manifest: dict
    warnings: list[str] = field(default_factory=list)


def _check_homes(plan: PlanFile, options: MissionOptions, frame: LocalFrame) -> None:
    """A vehicle launched from the ground takes off where its home is: at its depot slot."""
    for vehicle in plan.vehicles:
        home = options.homes.get(vehicle.id)
        if home is None or not vehicle.start.on_ground:
            continue
        east, north = frame.to_local(home.lat, home.lon)
        off = math.dist((float(east), float(north)), (vehicle.start.x, vehicle.start.y))
        if off > HOME_TOLERANCE_M:
            raise InputError(
                "<argument>",
                "homes",
                f"{vehicle.id} takes off from its depot slot ({vehicle.start.x:.1f},"
                f" {vehicle.start.y:.1f}) m; its home must be there, not {off:.1f} m away",
            )


def _check_flown(plan, instance, missions, options) -> None:
    """Fly the missions as written and check them with the independent safety checker."""
    by_id = {v.id: v for v in plan.vehicles}
    flown = {}
    for mission in missions:
        vehicle = by_id[mission.vehicle]
        lift = mission.home.amsl - instance.origin.amsl
        ground = (*mission.home_local, lift) if vehicle.start.on_ground else None
        air = None if ground else (vehicle.start.x, vehicle.start.y, plan.operating_altitude_m)
        try:
            flown[mission.vehicle] = flown_trajectory(
                mission, instance, ground, air, options.start_utc
            )
        except LateAtBarrierError as late:
            raise UnsafeExportError(f"{plan.instance}: {late}; nothing written") from None
    report = check_separation(flown, instance.flight.safety_distance)
    if not report.safe:
        first = report.violations[0]
        raise UnsafeExportError(
            f"{plan.instance}: flying the files as written, {first.first} and {first.second}"
            f" come {first.distance:.2f} m apart at t = {first.time:.1f} s; nothing written"
        )


def _check_altitudes(mission: VehicleMission, instance: Instance, source: str) -> list[str]:
    band = instance.altitude
    warnings = []
    flying = [i for i in mission.items if i.local is not None and i.command != NAV_LAND]
    for k, item in enumerate(mission.items):
        if item.local is None or item.command == NAV_LAND:
            continue
        for name, value in (
            ("above the GS take-off point", item.local[2]),
            ("above home", item.alt),
        ):
            if value > band.ceiling + ALTITUDE_TOLERANCE_M:
                raise InputError(
                    source,
                    f"{mission.vehicle}.items[{k}]",
                    f"altitude {value:.1f} m {name} is above the ceiling {band.ceiling:g} m",
                )
            if value < band.floor - ALTITUDE_TOLERANCE_M and item.command != NAV_TAKEOFF:
                raise InputError(
                    source,
                    f"{mission.vehicle}.items[{k}]",
                    f"altitude {value:.1f} m {name} is below the floor {band.floor:g} m",
                )
    highest = max(item.alt for item in flying)
    if highest > FENCE_ALT_MAX_DEFAULT_M:
        warnings.append(
            f"{mission.vehicle}: climbs to {highest:.0f} m above home, over ArduCopter's default"
            f" FENCE_ALT_MAX of {FENCE_ALT_MAX_DEFAULT_M:g} m: raise it if the fence is enabled"
        )
    farthest = max(
        math.dist(mission.home_local, cast("tuple[float, float, float]", item.local)[:2])
        for item in flying  # items with a local position only
    )
    if farthest > FENCE_RADIUS_DEFAULT_M:
        warnings.append(
            f"{mission.vehicle}: flies {farthest:.0f} m from home, beyond ArduCopter's default"
            f" FENCE_RADIUS of {FENCE_RADIUS_DEFAULT_M:g} m: raise it if the fence is enabled"
        )
    return warnings


def export_missions(
    instance: Instance,
    plan: PlanFile,
    file_format: FileFormat = "plan",
    options: MissionOptions | None = None,
    fence_margin_m: float = 30.0,
) -> Export:
    """Build, check and render the missions of every vehicle of a plan (nothing is written).

    Raises
    ------
    InputError
        No geodetic origin, a firmware and format or sync that do not fit, an altitude outside
        the band, a plan that does not match the instance.
    UnsafeExportError
        The missions, flown as written, fail the independent safety check or miss a barrier.

    Examples
    --------
    >>> import tempfile
    >>> import skyhaul_opt as sk
    >>> after = sk.read_instance("instances/paper/exp3-after.json")
    >>> plan = sk.plan_migration(after, None, sk.solve(after).configuration)  # a launch
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     sk.write_plan(plan, f"{folder}/plan.json")
    ...     plan_file = sk.read_plan(f"{folder}/plan.json")
    >>> export = sk.export_missions(after, plan_file, "plan", sk.MissionOptions(firmware="px4"))
    >>> sorted(export.files), export.manifest["firmware"]
    (['APP1.plan', 'APP2.plan', 'GS.plan', 'new-R1.plan'], 'px4')
    """
    options = options or MissionOptions()
    options.check()
    if not (math.isfinite(fence_margin_m) and fence_margin_m >= MIN_FENCE_MARGIN_M):
        raise InputError(
            "<argument>",
            "fence_margin_m",
            f"must be at least {MIN_FENCE_MARGIN_M:g} m, got {fence_margin_m:g}",
        )
    if instance.origin is None:
        raise InputError(
            instance.source,
            "origin",
            'mission export needs the GS take-off point\'s lat, lon and AMSL (add "origin")',
        )
    if file_format == "wpl" and options.firmware == "px4":
        raise InputError(
            "<argument>", "file_format", "PX4 has no WPL home row: use file_format='plan'"
        )
    if plan.instance != instance.name:
        raise InputError(
            instance.source,
            "name",
            f"the plan is for instance {plan.instance!r}, not {instance.name!r}",
        )
    unknown = sorted(set(options.homes) - {v.id for v in plan.vehicles})
    if unknown:
        raise InputError("<argument>", "homes", f"no vehicle {unknown[0]!r} in the plan")
    frame = LocalFrame(instance.origin)
    _check_homes(plan, options, frame)
    lifts = {v: home.amsl - instance.origin.amsl for v, home in options.homes.items()}
    check_plan_timing(plan, instance, lifts)
    times = barriers(plan, options)
    missions = [vehicle_mission(v, plan, instance, frame, options, times) for v in plan.vehicles]
    _check_flown(plan, instance, missions, options)

    warnings: list[str] = []
    files: dict[str, str] = {}
    for mission in missions:
        warnings += _check_altitudes(mission, instance, instance.source)
        name = f"{mission.vehicle}{SUFFIX[file_format]}"
        if file_format == "wpl":
            text = wpl_text(mission)
            parsed = parse_wpl(text, name)[1:]  # row 0 is the home position
        else:
            document = plan_document(
                mission, frame, options.firmware, instance.flight.horizontal_speed, fence_margin_m
            )
            text = plan_text(document)
            parsed = parse_plan(text, name)[0]
        _check_round_trip(mission, parsed, name)
        files[name] = text
    manifest = _manifest(instance, plan, file_format, options, times, missions, files, warnings)
    return Export(missions, files, manifest, warnings)


def _check_round_trip(mission: VehicleMission, parsed: list[ParsedItem], name: str) -> None:
    """The file, read back strictly, must say exactly what was built (to 1e-8)."""
    if len(parsed) != len(mission.items):
        raise UnsafeExportError(
            f"{name}: reads back {len(parsed)} items, built {len(mission.items)}: not written"
        )
    for k, (built, read) in enumerate(zip(mission.items, parsed, strict=True)):
        same = (built.command, built.frame) == (read.command, read.frame) and all(
            abs(a - b) <= ROUND_TRIP_TOLERANCE
            for a, b in zip(
                (*built.params, built.lat, built.lon, built.alt),
                (*read.params, read.x, read.y, read.z),
                strict=True,
            )
        )
        if not same:
            raise UnsafeExportError(
                f"{name}: item {k} reads back as {read}, built {built}: not written"
            )


def _manifest(instance, plan, file_format, options, times, missions, files, warnings) -> dict:
    names = list(files)
    return {
        "format": "skyhaul-missions",
        "version": 1,
        "instance": instance.name,
        "firmware": options.firmware,
        "file_format": file_format,
        "origin": {
            "lat": instance.origin.lat,
            "lon": instance.origin.lon,
            "amsl": instance.origin.amsl,
        },
        "sync": {
            "method": options.sync,
            "description": SYNC_DESCRIPTION[options.sync],
            "margin_s": options.margin_s,
            "start_utc": times[0].utc.isoformat().replace("+00:00", "Z") if times[0].utc else None,
            "barriers": [
                {
                    "name": b.name,
                    "at_s": b.at_s,
                    "utc": b.utc.isoformat().replace("+00:00", "Z") if b.utc else None,
                }
                for b in times
            ],
        },
        "plan_makespan_s": plan.makespan_s,
        "vehicles": [
            {
                "id": m.vehicle,
                "role": m.role,
                "file": name,
                "home": {"lat": m.home.lat, "lon": m.home.lon, "amsl": m.home.amsl},
                "items": len(m.items),
                "departures_s": [round(t, 3) for t in m.departures_s],
            }
            for m, name in zip(missions, names, strict=True)
        ],
        "notes": [
            "Headings are compass degrees of the airframe's reference axis (the nose), from which"
            " the radios' mounting offsets are measured: heading = (90 - yaw_deg) mod 360.",
            "ArduCopter turns the nose toward the next waypoint in transit unless WP_YAW_BEHAVIOR"
            " = 0; the radios are re-aimed by the final CONDITION_YAW (ArduPilot) or the"
            " loiter's yaw (PX4) either way.",
            f"The plan assumes {instance.flight.climb_rate:g} m/s vertical speed: set"
            " WPNAV_SPEED_UP/DN (ArduPilot) or MPC_Z_V_AUTO_UP/DN (PX4) to at least that.",
            "Frame-3 altitudes are above each vehicle's home; give --home for a vehicle whose"
            " home is not the GS take-off point (or its depot slot) so they are corrected.",
        ],
        "warnings": warnings,
    }


# A geofence nearer the flown path than GNSS position error trips the failsafe on noise, and a
# vehicle that never leaves home (the GS) would get a fence of radius 0, which QGC refuses.
MIN_FENCE_MARGIN_M = 5.0

__all__ = ["Export", "UnsafeExportError", "export_missions"]
