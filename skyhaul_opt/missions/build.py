"""Per-vehicle mission items from a checked migration plan (MISSIONS.md, "Migration template").

Every vehicle flies the same template::

    TAKEOFF (climbs where it stands; a no-op for a vehicle already at operating altitude)
    DO_CHANGE_SPEED (the plan's horizontal speed)
    [NAV_DELAY to the start barrier]
    WAYPOINT start x, y at the layer altitude, hold          -- phase 1, vertical
    [NAV_DELAY to barrier 1]
    WAYPOINT target x, y at the layer altitude, hold         -- phase 2, horizontal
    [NAV_DELAY to barrier 2]
    WAYPOINT target x, y at operating altitude, hold         -- phase 3, vertical
      (a relay returning to the depot lands instead: NAV_LAND, and its mission ends)
    [NAV_DELAY to barrier 3]
    CONDITION_YAW new heading (ArduPilot only)               -- phase 4, yaw
    LOITER_UNLIM target x, y at operating altitude, p4 = new heading

Synchronization between vehicles is one of:

- ``utc`` (ArduPilot only): the bracketed NAV_DELAY items, ``p1 = -1`` and ``p2..p4`` the UTC
  hour, minute and second of each barrier: a real barrier, each vehicle waits for the clock;
- ``hold``: no NAV_DELAY; each waypoint's hold time is what the plan computes from the vehicle's
  own climb and flight times, so that with every mission started at the same moment each
  vehicle leaves a waypoint when the phase's slowest vehicle is due there.

Barrier ``k`` (``k = 1, 2, 3``) is the plan's phase end ``t_k`` plus ``k`` margins, rounded up to
whole seconds: a vehicle slower than planned by up to the margin per phase still arrives in
time. Hold times are whole seconds (ArduPilot stores ``p1`` as an integer) rounded down, so a
vehicle leaves at most 1 s before its barrier; the margin is at least 2 s to cover that.
"""

from __future__ import annotations

import datetime as dt
import math
from dataclasses import dataclass, field
from typing import Literal, cast

from skyhaul_opt.errors import InputError
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.migration.plan import YAW_RATE_DEG_S
from skyhaul_opt.migration.plan_file import PlanFile, VehicleSpec
from skyhaul_opt.missions.geodesy import LocalFrame
from skyhaul_opt.missions.items import (
    CONDITION_YAW,
    DO_CHANGE_SPEED,
    FRAME_MISSION,
    FRAME_RELATIVE_ALT,
    NAV_DELAY,
    NAV_LAND,
    NAV_LOITER_UNLIM,
    NAV_TAKEOFF,
    NAV_WAYPOINT,
    SPEED_TYPE_GROUND,
    MissionItem,
    compass_heading,
    rounded,
)

Firmware = Literal["ardupilot", "px4"]
Sync = Literal["utc", "hold"]
MIN_MARGIN_S = 2.0
TIME_TOLERANCE_S = 1e-6


@dataclass(frozen=True)
class Home:
    """A vehicle's home: where frame-3 altitudes are measured from."""

    lat: float
    lon: float
    amsl: float


@dataclass(frozen=True)
class Barrier:
    """A synchronization point: seconds after the start, and its UTC time if any."""

    name: str
    at_s: float
    utc: dt.datetime | None = None


@dataclass
class VehicleMission:
    """One vehicle's mission: its home and its items (without the WPL home row)."""

    vehicle: str
    role: str
    home: Home
    home_local: tuple[float, float]
    items: list[MissionItem]
    departures_s: list[float] = field(default_factory=list)


@dataclass(frozen=True)
class MissionOptions:
    """How to turn a plan into missions."""

    firmware: Firmware = "ardupilot"
    sync: Sync = "hold"
    start_utc: dt.datetime | None = None
    margin_s: float = 5.0
    homes: dict[str, Home] = field(default_factory=dict)

    def check(self) -> None:
        """Refuse combinations the autopilots cannot fly."""
        if self.sync == "utc" and self.firmware == "px4":
            raise InputError(
                "<argument>", "sync", "PX4 has no absolute-time delay; use sync='hold'"
            )
        if self.sync == "utc" and self.start_utc is None:
            raise InputError("<argument>", "start_utc", "sync='utc' needs the start time")
        if not (math.isfinite(self.margin_s) and self.margin_s >= MIN_MARGIN_S):
            raise InputError(
                "<argument>",
                "margin_s",
                f"must be at least {MIN_MARGIN_S:g} s (holds are whole seconds), got"
                f" {self.margin_s:g}",
            )


def barriers(plan: PlanFile, options: MissionOptions) -> list[Barrier]:
    """The start barrier and the ends of the three movement phases, with margins."""
    if len(plan.phases) != 4:
        raise InputError(plan.instance, "phases", f"expected 4 phases, got {len(plan.phases)}")
    out = [Barrier("start", 0.0)]
    for k, phase in enumerate(plan.phases[:3], start=1):
        out.append(Barrier(phase.name, float(math.ceil(phase.end_s + k * options.margin_s))))
    if options.start_utc is not None:
        start = options.start_utc.replace(microsecond=0)
        if start < options.start_utc:
            start += dt.timedelta(seconds=1)
        out = [Barrier(b.name, b.at_s, start + dt.timedelta(seconds=b.at_s)) for b in out]
    return out


def _own_durations(
    vehicle: VehicleSpec, instance: Instance, operating: float, lift: float = 0.0
) -> list[float]:
    """The vehicle's climb, flight and descent times (s).

    ``lift`` is its home's elevation above the GS take-off point: a vehicle launched from a
    lower home climbs farther.
    """
    flight = instance.flight
    z0 = lift if vehicle.start.on_ground else operating
    z1 = 0.0 if vehicle.end.on_ground else operating
    layer = vehicle.layer_altitude_m
    return [
        abs(layer - z0) / flight.climb_rate,
        vehicle.distance_m / flight.horizontal_speed,
        abs(layer - z1) / flight.climb_rate,
    ]


def check_plan_timing(
    plan: PlanFile, instance: Instance, lifts: dict[str, float] | None = None
) -> None:
    """The plan's phases must leave every vehicle time for its own moves at these speeds.

    ``lifts`` gives, per vehicle, its home's elevation above the GS take-off point (0 when
    missing): a launch from a lower home needs a longer climb.
    """
    lifts = lifts or {}
    for vehicle in plan.vehicles:
        own = _own_durations(
            vehicle, instance, plan.operating_altitude_m, lifts.get(vehicle.id, 0.0)
        )
        for k, (phase, need) in enumerate(zip(plan.phases[:3], own, strict=True)):
            length = phase.end_s - phase.start_s
            if need > length + TIME_TOLERANCE_S:
                raise InputError(
                    plan.instance,
                    f"phases[{k}]",
                    f"lasts {length:.1f} s but {vehicle.id} needs {need:.1f} s at the"
                    f" instance's speeds ({instance.source}) from its home: plan, instance and"
                    " homes do not match",
                )


class _Builder:
    """Items of one vehicle, in local coordinates converted as they are added."""

    def __init__(self, frame: LocalFrame, home: Home, origin_amsl: float) -> None:
        self.frame = frame
        self.lift = home.amsl - origin_amsl  # frame 3 altitudes are above the vehicle's home
        self.items: list[MissionItem] = []

    def at(self, command, x, y, up, params, note) -> None:
        lat, lon = self.frame.to_geodetic(x, y)
        # the callers give the four params a mission item has
        four = cast("tuple[float, float, float, float]", tuple(rounded(p) for p in params))
        self.items.append(
            MissionItem(
                command=command,
                frame=FRAME_RELATIVE_ALT,
                params=four,
                lat=rounded(lat),
                lon=rounded(lon),
                alt=rounded(up - self.lift) if command != NAV_LAND else 0.0,
                local=(float(x), float(y), float(up)),
                note=note,
            )
        )

    def command(self, command, params, note) -> None:
        # the callers give the four params a mission item has
        four = cast("tuple[float, float, float, float]", tuple(rounded(p) for p in params))
        self.items.append(MissionItem(command, FRAME_MISSION, four, note=note))

    def delay_until(self, barrier: Barrier) -> None:
        utc = barrier.utc
        assert utc is not None
        self.command(NAV_DELAY, (-1, utc.hour, utc.minute, utc.second), f"barrier: {barrier.name}")


def vehicle_mission(
    vehicle: VehicleSpec,
    plan: PlanFile,
    instance: Instance,
    frame: LocalFrame,
    options: MissionOptions,
    times: list[Barrier],
) -> VehicleMission:
    """The mission of one vehicle of a plan."""
    operating = plan.operating_altitude_m
    (x0, y0), (x1, y1) = (vehicle.start.x, vehicle.start.y), (vehicle.end.x, vehicle.end.y)
    home_local = (x0, y0) if vehicle.start.on_ground else (0.0, 0.0)
    home = options.homes.get(vehicle.id)
    if home is None:
        lat, lon = frame.to_geodetic(*home_local)
        home = Home(rounded(lat), rounded(lon), frame.origin.amsl)
    else:
        east, north = frame.to_local(home.lat, home.lon)
        home_local = (float(east), float(north))
    build = _Builder(frame, home, frame.origin.amsl)
    start_heading = compass_heading(vehicle.yaw_start_deg)
    end_heading = compass_heading(vehicle.yaw_end_deg)
    layer = vehicle.layer_altitude_m
    utc = options.sync == "utc"

    takeoff_alt = layer if vehicle.start.on_ground else operating
    build.at(NAV_TAKEOFF, x0, y0, takeoff_alt, (0, 0, 0, start_heading), "take off")
    build.command(
        DO_CHANGE_SPEED, (SPEED_TYPE_GROUND, instance.flight.horizontal_speed, -1, 0), "speed"
    )
    if utc and not vehicle.start.on_ground:
        # a launch's takeoff is its phase 1: it starts climbing when its mission starts (at or
        # before the start time); a start barrier after the climb could already have passed
        build.delay_until(times[0])

    own = _own_durations(vehicle, instance, operating, build.lift)
    clock, departures = 0.0, []
    legs = [
        ((x0, y0, layer), "phase 1: to layer"),
        ((x1, y1, layer), "phase 2: horizontal"),
        ((x1, y1, operating), "phase 3: to operating altitude"),
    ]
    for k, ((x, y, up), note) in enumerate(legs):
        clock += own[k]
        hold = 1.0 if utc else max(1.0, math.floor(times[k + 1].at_s - clock + TIME_TOLERANCE_S))
        if k == 2 and vehicle.end.on_ground:
            build.at(NAV_LAND, x, y, 0.0, (0, 0, 0, start_heading), "phase 3: land at depot")
            departures.append(clock)
            return VehicleMission(
                vehicle.id, vehicle.role, home, home_local, build.items, departures
            )
        build.at(NAV_WAYPOINT, x, y, up, (hold, 0, 0, start_heading), note)
        clock += hold
        if utc:
            build.delay_until(times[k + 1])
            clock = times[k + 1].at_s
        departures.append(clock)
    if options.firmware == "ardupilot":
        build.command(CONDITION_YAW, (end_heading, YAW_RATE_DEG_S, 0, 0), "phase 4: yaw")
    build.at(NAV_LOITER_UNLIM, x1, y1, operating, (0, 0, 0, end_heading), "hold position")
    return VehicleMission(vehicle.id, vehicle.role, home, home_local, build.items, departures)


# A migration starts now or soon; these bounds only keep the barrier times (start + up to a
# day of plan) inside what datetime can represent.
FIRST_START_YEAR = 2000
LAST_START_YEAR = 2200


def parse_utc(text: str) -> dt.datetime:
    """An ISO 8601 UTC time (``2026-12-14T10:00:00Z``) as an aware datetime."""
    try:
        value = dt.datetime.fromisoformat(text.replace("Z", "+00:00"))
    except ValueError:
        raise InputError(
            "<argument>", "start_utc", f"must be ISO 8601 like 2026-12-14T10:00:00Z, got {text!r}"
        ) from None
    if value.tzinfo is None or value.utcoffset() != dt.timedelta(0):
        raise InputError("<argument>", "start_utc", f"must be in UTC (end with Z), got {text!r}")
    if not FIRST_START_YEAR <= value.year <= LAST_START_YEAR:
        raise InputError(
            "<argument>",
            "start_utc",
            f"must lie in the years {FIRST_START_YEAR}-{LAST_START_YEAR}, got {text!r}",
        )
    return value
