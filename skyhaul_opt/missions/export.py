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

from skyhaul_opt.errors import InputError
from skyhaul_opt.instance.geodesy import LocalFrame
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.migration.ground_stations import nearest_depot
from skyhaul_opt.migration.moves import depot_slots
from skyhaul_opt.migration.plan_file import PlanFile
from skyhaul_opt.missions.autopilot import plan_model
from skyhaul_opt.missions.barriers import barriers, check_plan_timing
from skyhaul_opt.missions.build import VehicleMission, expected_durations, vehicle_mission
from skyhaul_opt.missions.flight_check import (
    UnsafeExportError,
    auto_margin,
    check_flown,
)
from skyhaul_opt.missions.items import NAV_LAND, NAV_TAKEOFF
from skyhaul_opt.missions.manifest import manifest as build_manifest
from skyhaul_opt.missions.options import MissionOptions
from skyhaul_opt.missions.qgc_plan import plan_document, plan_text
from skyhaul_opt.missions.strict import ParsedItem, parse_plan, parse_rally, parse_wpl
from skyhaul_opt.missions.wpl import wpl_text

# ArduCopter defaults: FENCE_ALT_MAX 100 m, FENCE_RADIUS 300 m (active once the fence is enabled)
FENCE_ALT_MAX_DEFAULT_M = 100.0
FENCE_RADIUS_DEFAULT_M = 300.0
RALLY_LIMIT_DEFAULT_M = 300.0  # ArduCopter RALLY_LIMIT_KM 0.3 (AP_Rally.cpp)
ALTITUDE_TOLERANCE_M = 1e-6
ROUND_TRIP_TOLERANCE = 1e-8
HOME_TOLERANCE_M = 1.0

FileFormat = Literal["plan", "wpl"]
SUFFIX = {"plan": ".plan", "wpl": ".waypoints"}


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


def rally_slots(plan: PlanFile, instance: Instance) -> dict[str, tuple[float, float]]:
    """Each vehicle's own ground slot, where its rally point stands (at its layer).

    A vehicle launched from, or landing at, a depot slot keeps that slot; every other one gets
    a slot of its own on the depot's rings (:func:`~skyhaul_opt.migration.moves.depot_slots`),
    clear of every position of the plan and of the other slots, so that the rally points are
    pairwise more than the safety distance apart.
    """
    slots: dict[str, tuple[float, float]] = {}
    for v in plan.vehicles:
        if v.start.on_ground:
            slots[v.id] = (v.start.x, v.start.y)
        elif v.end.on_ground:
            slots[v.id] = (v.end.x, v.end.y)
    occupied = [(0.0, 0.0)]
    occupied += [(e.x, e.y) for v in plan.vehicles for e in (v.start, v.end)]
    # each other vehicle's slot is on the rings of its nearest GS (the one GS: the origin)
    depots = [(v.end.x, v.end.y) for v in plan.vehicles if v.role == "gs"] or [(0.0, 0.0)]
    nearest: dict[tuple[float, float], list[str]] = {d: [] for d in depots}
    for v in plan.vehicles:
        if v.id not in slots:
            here = (v.end.x, v.end.y)
            nearest[depots[nearest_depot(depots, here)]].append(v.id)
    for depot, rest in nearest.items():
        found = depot_slots(instance, depot, len(rest), occupied)
        occupied += found
        slots.update(zip(rest, found, strict=True))
    return slots


def _check_altitudes(
    mission: VehicleMission, instance: Instance, source: str, firmware: str
) -> list[str]:
    band = instance.altitude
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
    farthest = max(
        math.dist(mission.home_local, cast("tuple[float, float, float]", item.local)[:2])
        for item in flying  # items with a local position only
    )
    return fence_warnings(mission.vehicle, firmware, highest, farthest)


def fence_warnings(vehicle: str, firmware: str, highest: float, farthest: float) -> list[str]:
    """Warnings about the target firmware's fence defaults (its own parameter names only)."""
    if firmware == "px4":
        # GF_MAX_HOR_DIST and GF_MAX_VER_DIST default to 0 (disabled): only a set one limits
        return [
            f"{vehicle}: flies {farthest:.0f} m from home and {highest:.0f} m above it: if"
            " GF_MAX_HOR_DIST or GF_MAX_VER_DIST is set (PX4's default 0 disables it), it must"
            " exceed these"
        ]
    warnings = []
    if highest > FENCE_ALT_MAX_DEFAULT_M:
        warnings.append(
            f"{vehicle}: climbs to {highest:.0f} m above home, over ArduCopter's default"
            f" FENCE_ALT_MAX of {FENCE_ALT_MAX_DEFAULT_M:g} m: raise it if the fence is enabled"
        )
    if farthest > FENCE_RADIUS_DEFAULT_M:
        warnings.append(
            f"{vehicle}: flies {farthest:.0f} m from home, beyond ArduCopter's default"
            f" FENCE_RADIUS of {FENCE_RADIUS_DEFAULT_M:g} m: raise it if the fence is enabled"
        )
    if farthest > RALLY_LIMIT_DEFAULT_M:
        warnings.append(
            f"{vehicle}: flies {farthest:.0f} m from its rally point's area, beyond ArduCopter's"
            f" default RALLY_LIMIT_KM of {RALLY_LIMIT_DEFAULT_M / 1000:g} km (farther rally"
            " points are ignored and RTL goes home): raise it"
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
    vehicle_model = options.vehicle_model
    planned = plan_model(instance, options.firmware)
    own = {
        v.id: expected_durations(v, plan, instance, frame, options, vehicle_model)
        for v in plan.vehicles
    }
    plan_own = {
        v.id: expected_durations(v, plan, instance, frame, options, planned) for v in plan.vehicles
    }
    margin = options.margin_s
    if margin is None:
        margin = auto_margin(own, plan_own, options.max_start_skew_s)
    lengths = [
        max(phase.end_s - phase.start_s, *(own[v.id][k] for v in plan.vehicles))
        for k, phase in enumerate(plan.phases[:3])
    ]
    times = barriers(plan, margin, options.start_utc, lengths)
    slots = rally_slots(plan, instance)
    missions = [
        vehicle_mission(v, plan, instance, frame, options, times, own[v.id], slots[v.id])
        for v in plan.vehicles
    ]
    check_flown(plan, instance, missions, options, [planned, vehicle_model], margin)

    warnings: list[str] = []
    files: dict[str, str] = {}
    for mission in missions:
        warnings += _check_altitudes(mission, instance, instance.source, options.firmware)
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
            rally = mission.rally
            written = parse_rally(text, name)
            if rally is None or written != [(rally.lat, rally.lon, rally.alt)]:
                raise UnsafeExportError(f"{name}: rally point reads back as {written}: not written")
        _check_round_trip(mission, parsed, name)
        files[name] = text
    manifest = build_manifest(
        instance, plan, file_format, options, margin, times, missions, files, warnings
    )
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


# A geofence nearer the flown path than GNSS position error trips the failsafe on noise, and a
# vehicle that never leaves home (the GS) would get a fence of radius 0, which QGC refuses.
MIN_FENCE_MARGIN_M = 5.0

__all__ = ["Export", "UnsafeExportError", "export_missions"]
