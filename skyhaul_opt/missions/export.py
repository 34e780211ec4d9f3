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
from skyhaul_opt.instance.geodesy import LocalFrame
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.migration.moves import depot_slots
from skyhaul_opt.migration.plan_file import PlanFile
from skyhaul_opt.migration.safety import check_separation
from skyhaul_opt.missions.autopilot import AutopilotModel, plan_model
from skyhaul_opt.missions.build import (
    MIN_MARGIN_S,
    PX4_ACCEPTANCE_M,
    MissionOptions,
    VehicleMission,
    barriers,
    check_plan_timing,
    expected_durations,
    start_position,
    vehicle_mission,
)
from skyhaul_opt.missions.flight import LateAtBarrierError, flown_trajectory
from skyhaul_opt.missions.items import NAV_LAND, NAV_TAKEOFF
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
SYNC_DESCRIPTION = {
    "utc": "NAV_DELAY to absolute UTC times (ArduPilot): every vehicle waits for the clock at"
    " each phase's end. A vehicle that reaches a barrier after its time waits until the same"
    " time the next day: abort it and re-plan. Go through the checklist first.",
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


@dataclass(frozen=True)
class FlightCase:
    """One way of flying the files: a model and one vehicle's start skew."""

    model: AutopilotModel
    late: str | None = None  # the vehicle that starts late (None: all at once)
    skew_s: float = 0.0

    def describe(self) -> str:
        """In words, for a refusal."""
        start = f", {self.late} starting {self.skew_s:g} s late" if self.late else ""
        return f"at {self.model.name}{start}"


def flight_cases(
    models: list[AutopilotModel], vehicles: list[str], max_skew_s: float
) -> list[FlightCase]:
    """Every model, with all vehicles on time and with each vehicle up to ``max_skew_s`` late.

    With hold sync a pair's separation depends only on the difference of its two start times,
    so one vehicle late at a time, in whole seconds up to the maximum (and the maximum), covers
    every pair's skews on that grid.
    """
    skews = sorted({*(float(k) for k in range(1, int(max_skew_s) + 1)), float(max_skew_s)})
    cases = []
    for model in models:
        cases.append(FlightCase(model))
        cases += [FlightCase(model, v, d) for v in vehicles for d in skews if d > 0]
    return cases


# per firmware, the speeds a vehicle flies by whatever the file says (the others it carries)
UNCARRIED = {
    "ardupilot": ("takeoff_mps", "takeoff_ramp_s"),
    "px4": ("climb_mps", "descent_mps", "takeoff_mps", "takeoff_ramp_s"),
}


def _advice(case: FlightCase, planned: AutopilotModel, margin_s: float) -> str:
    """What to change when ``case`` loses separation."""
    if case.late is not None:
        return (
            f"start every mission within {max(case.skew_s - 1, 0):g} s of the others, or raise"
            f" --margin above {margin_s:g} s"
        )
    if case.model is planned:
        return "the files do not fly the plan's trajectories: re-plan with skyhaul migrate"
    keys = [
        key
        for key in UNCARRIED[case.model.firmware]
        if getattr(case.model, key) != getattr(planned, key)
    ]
    differ = "; ".join(case.model.sources.get(key, key) for key in keys)
    return (
        f"the vehicles fly by {differ}: set them to the plan's speeds or give the vehicles'"
        f" parameters with --vehicle-params, or raise --margin above {margin_s:g} s"
    )


def _check_flown(plan, instance, missions, options, models, margin_s) -> None:
    """Fly the files in every case and check them with the independent safety checker."""
    by_id = {v.id: v for v in plan.vehicles}
    origin = instance.origin.amsl
    starts = {m.vehicle: start_position(m, by_id[m.vehicle], plan, origin) for m in missions}
    by_name = {m.vehicle: m for m in missions}

    def fly(mission, model, skew):
        ground, air = starts[mission.vehicle]
        return flown_trajectory(mission, model, ground, air, options.start_utc, skew)

    base: dict[int, dict] = {}  # by id(model): models hold a mapping, so they do not hash
    names = [m.vehicle for m in missions]
    for case in flight_cases(models, names, options.max_start_skew_s):
        try:
            if id(case.model) not in base:
                base[id(case.model)] = {m.vehicle: fly(m, case.model, 0.0) for m in missions}
            flown = dict(base[id(case.model)])
            if case.late is not None:
                flown[case.late] = fly(by_name[case.late], case.model, case.skew_s)
        except LateAtBarrierError as late:
            raise UnsafeExportError(
                f"{plan.instance}: flying the files {case.describe()}, {late}; nothing written"
                f" ({_advice(case, models[0], margin_s)})"
            ) from None
        report = check_separation(
            flown,
            instance.flight.safety_distance,
            involving=case.late,
            altitude_error=instance.altitude.error,
        )
        if not report.safe:
            first = report.violations[0]
            error = instance.altitude.error
            off = f" (each up to {error:g} m off its altitude)" if error > 0 else ""
            raise UnsafeExportError(
                f"{plan.instance}: flying the files {case.describe()}, {first.first} and"
                f" {first.second} come {first.distance:.2f} m apart{off} at"
                f" t = {first.time:.1f} s; nothing written"
                f" ({_advice(case, models[0], margin_s)})"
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
            nearest[min(depots, key=lambda d: math.dist(d, here))].append(v.id)
    for depot, rest in nearest.items():
        found = depot_slots(instance, depot, len(rest), occupied)
        occupied += found
        slots.update(zip(rest, found, strict=True))
    return slots


def auto_margin(
    own: dict[str, list[float]], plan_own: dict[str, list[float]], max_skew_s: float
) -> float:
    """The smallest margin that covers the skew and the speed differences (whole seconds).

    Each phase gets ``MIN_MARGIN_S`` (hold rounding), the largest start skew, and the largest
    difference, over vehicles and phases, between a phase's duration at the vehicle's speeds
    and at the plan's: a vehicle flying at the plan's speeds leaves that much earlier or later.
    """
    spread = max(
        (abs(a - b) for v in own for a, b in zip(own[v], plan_own[v], strict=True)), default=0.0
    )
    return float(math.ceil(MIN_MARGIN_S + max_skew_s + spread - 1e-9))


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
    _check_flown(plan, instance, missions, options, [planned, vehicle_model], margin)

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
    manifest = _manifest(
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


def firmware_notes(instance: Instance, options: MissionOptions) -> list[str]:
    """The manifest's notes for the target firmware, in its own parameter names."""
    climb = instance.flight.climb_rate
    model = options.vehicle_model
    if options.firmware == "px4":
        notes = [
            "Headings are compass degrees of the airframe's reference axis (the nose), from"
            " which the radios' mounting offsets are measured: heading = (90 - yaw_deg) mod 360;"
            " the loiter's yaw re-aims the radios at the end.",
            f"PX4 reads every DO_CHANGE_SPEED as a horizontal speed, so the files carry only"
            f" the plan's {instance.flight.horizontal_speed:g} m/s; the vertical speeds are the"
            f" vehicle's MPC_Z_V_AUTO_UP / MPC_Z_V_AUTO_DN (flown here at"
            f" {model.climb_mps:g} / {model.descent_mps:g} m/s; the plan assumes {climb:g} m/s)"
            f" and take-offs climb at MPC_TKO_SPEED ({model.takeoff_mps:g} m/s after the"
            f" {model.takeoff_ramp_s:g} s ramp MPC_TKO_RAMP_T).",
            f"Every waypoint carries an acceptance radius of {PX4_ACCEPTANCE_M:g} m (param2),"
            " so NAV_ACC_RAD does not apply to it.",
            "Failsafe return: each file's rally point (its own slot, at its own layer); with"
            " RTL_TYPE 0 (the default) PX4 returns to the closest of home and its rally point."
            " Set RTL_RETURN_ALT per vehicle to its rtl_altitude_m so that returns stay on their"
            " layers.",
        ]
    else:
        notes = [
            "Headings are compass degrees of the airframe's reference axis (the nose), from"
            " which the radios' mounting offsets are measured: heading = (90 - yaw_deg) mod 360.",
            "ArduCopter turns the nose toward the next waypoint in transit unless"
            " WP_YAW_BEHAVIOR = 0; the final CONDITION_YAW re-aims the radios either way.",
            f"The files set the plan's speeds with DO_CHANGE_SPEED (horizontal"
            f" {instance.flight.horizontal_speed:g} m/s, climb and descent {climb:g} m/s; climb"
            " and descent types need ArduCopter 4.0 or later, ArduPilot PR 9535); take-offs"
            f" climb at WPNAV_SPEED_UP ({model.takeoff_mps:g} m/s).",
            "Failsafe return: each vehicle's rally point (its own slot, at its own layer). Set"
            " RALLY_INCL_HOME = 0 so that RTL goes to it rather than home, and RTL_ALT per"
            " vehicle to its rtl_altitude_m (in cm) so that returns stay on their layers; a"
            " .waypoints file cannot carry the rally point: upload it from the manifest.",
        ]
    notes.append(
        "Frame-3 altitudes are above each vehicle's home; give --home for a vehicle whose home"
        " is not the GS take-off point (or its depot slot) so they are corrected."
    )
    return notes


UTC_CHECKLIST = [
    "Before upload, on every vehicle: a 3-D GPS fix and valid GPS time (SYSTEM_TIME"
    " time_unix_usec set). Without it ArduPilot's NAV_DELAY to a UTC time returns a zero delay"
    " and the vehicle skips every barrier.",
    "Upload and arm every vehicle before the start time; start each mission before it. A"
    " mission started after a barrier's time waits for it until the next day (ArduPilot issue"
    " 8226): the files have no barrier at the start for that reason.",
    "Watchdog: abort (RTL) a vehicle whose reported delay ('Delaying N sec') exceeds the time"
    " left to its barrier, or that is still flying a phase after the phase's barrier.",
]


def _manifest(
    instance, plan, file_format, options, margin, times, missions, files, warnings
) -> dict:
    names = list(files)
    model = options.vehicle_model
    return {
        "format": "skyhaul-missions",
        "version": 2,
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
            "margin_s": margin,
            "max_start_skew_s": options.max_start_skew_s,
            "start_utc": times[0].utc.isoformat().replace("+00:00", "Z") if times[0].utc else None,
            "barriers": [
                {
                    "name": b.name,
                    "at_s": b.at_s,
                    "utc": b.utc.isoformat().replace("+00:00", "Z") if b.utc else None,
                }
                for b in times
            ],
            "checklist": UTC_CHECKLIST if options.sync == "utc" else [],
        },
        "flown_at": {
            "vehicle": model.name,
            "speeds": dict(model.sources),
            "also": "the plan's speeds, and each vehicle starting up to"
            f" {options.max_start_skew_s:g} s late",
            "altitude_error_m": instance.altitude.error,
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
                "rally": None
                if m.rally is None
                else {"lat": m.rally.lat, "lon": m.rally.lon, "alt_m": m.rally.alt},
                "rtl_altitude_m": None if m.rally is None else m.rally.alt,
            }
            for m, name in zip(missions, names, strict=True)
        ],
        "notes": firmware_notes(instance, options),
        "warnings": warnings,
    }


# A geofence nearer the flown path than GNSS position error trips the failsafe on noise, and a
# vehicle that never leaves home (the GS) would get a fence of radius 0, which QGC refuses.
MIN_FENCE_MARGIN_M = 5.0

__all__ = ["Export", "UnsafeExportError", "export_missions"]
