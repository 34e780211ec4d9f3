"""Per-vehicle mission items from a checked migration plan (MISSIONS.md, "Migration template").

Every vehicle flies the same template::

    TAKEOFF (climbs where it stands; a no-op for a vehicle already at operating altitude)
    DO_CHANGE_SPEED the plan's horizontal speed
    DO_CHANGE_SPEED climb, DO_CHANGE_SPEED descent (ArduCopter only: PX4 would read them as
      horizontal speeds; its vertical speeds are the vehicle's MPC_Z_V_AUTO_UP/DN)
    WAYPOINT start x, y at the layer altitude, hold          -- phase 1, vertical
    [NAV_DELAY to barrier 1]
    WAYPOINT target x, y at the layer altitude, hold         -- phase 2, horizontal
    [NAV_DELAY to barrier 2]
    WAYPOINT target x, y at operating altitude, hold         -- phase 3, vertical
      (a relay returning to the depot lands instead: NAV_LAND, and its mission ends)
    [NAV_DELAY to barrier 3]
    CONDITION_YAW new heading (ArduPilot only)               -- phase 4, yaw
    LOITER_UNLIM target x, y at operating altitude, p4 = new heading

PX4 waypoints carry an acceptance radius of ``PX4_ACCEPTANCE_M`` in ``param2`` (without it
PX4 counts a waypoint reached 10 m out, ``NAV_ACC_RAD``, and starts its hold early).

Synchronization between vehicles is one of:

- ``hold`` (the default): no NAV_DELAY; each waypoint's hold time is computed from the
  vehicle's own durations as its firmware flies the file (:func:`expected_durations`, at the
  firmware's defaults or the given parameters), so that with every mission started at the same
  moment each vehicle leaves a waypoint at the phase's barrier;
- ``utc`` (ArduPilot only): the bracketed NAV_DELAY items, ``p1 = -1`` and ``p2..p4`` the UTC
  hour, minute and second of each barrier: a real barrier, each vehicle waits for the clock.
  There is no barrier at the mission's start: a vehicle whose mission starts a second after
  it would wait until the same time the next day (ArduPilot issue 8226).

Barrier ``k`` (``k = 1, 2, 3``) is barrier ``k - 1`` plus the phase's length (the plan's, or the
longest a vehicle needs at its firmware's speeds) plus a margin, rounded up to whole seconds.
Hold times are whole seconds (ArduPilot stores ``p1`` as an integer) rounded down, so a vehicle
leaves at most 1 s before its barrier; the margin is at least 2 s to cover that.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import cast

from skyhaul_opt.instance.geodesy import LocalFrame
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.migration.plan import YAW_RATE_DEG_S
from skyhaul_opt.migration.plan_file import PlanFile, VehicleSpec
from skyhaul_opt.missions.autopilot import AutopilotModel
from skyhaul_opt.missions.barriers import TIME_TOLERANCE_S, Barrier
from skyhaul_opt.missions.flight import reach_times
from skyhaul_opt.missions.items import (
    CONDITION_YAW,
    DO_CHANGE_SPEED,
    FRAME_MISSION,
    FRAME_RELATIVE_ALT,
    NAV_DELAY,
    NAV_LAND,
    NAV_LOITER_UNLIM,
    NAV_RALLY_POINT,
    NAV_TAKEOFF,
    NAV_WAYPOINT,
    SPEED_TYPE_CLIMB,
    SPEED_TYPE_DESCENT,
    SPEED_TYPE_GROUND,
    MissionItem,
    compass_heading,
    rounded,
)
from skyhaul_opt.missions.options import PX4_ACCEPTANCE_M, Home, MissionOptions


@dataclass
class VehicleMission:
    """One vehicle's mission: its home and its items (without the WPL home row)."""

    vehicle: str
    role: str
    home: Home
    home_local: tuple[float, float]
    items: list[MissionItem]
    departures_s: list[float] = field(default_factory=list)
    rally: MissionItem | None = None  # where a failsafe return goes (its own slot and layer)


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

    def point(self, x, y, up, note) -> MissionItem:
        """A positional item that is not part of the mission (a rally point)."""
        lat, lon = self.frame.to_geodetic(x, y)
        return MissionItem(
            command=NAV_RALLY_POINT,
            frame=FRAME_RELATIVE_ALT,
            params=(0.0, 0.0, 0.0, 0.0),
            lat=rounded(lat),
            lon=rounded(lon),
            alt=rounded(up - self.lift),
            local=(float(x), float(y), float(up)),
            note=note,
        )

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
    times: list[Barrier] | None,
    own: list[float] | None = None,
    rally: tuple[float, float] | None = None,
) -> VehicleMission:
    """The mission of one vehicle of a plan.

    Parameters
    ----------
    vehicle, plan, instance, frame, options
        What to fly, and how.
    times
        The barriers; ``None`` for a draft with zero holds and no ``NAV_DELAY`` (flown by
        :func:`expected_durations` to learn each leg's duration).
    own
        The vehicle's three phase durations as it will fly them (hold sync: the holds make it
        leave each waypoint at the barrier).
    rally
        The vehicle's own ground slot ``(x, y)``: its rally point is there, at its layer.
    """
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
    layer = vehicle.layer_altitude_m
    point = None if rally is None else build.point(*rally, layer, "rally: own slot and layer")
    start_heading = compass_heading(vehicle.yaw_start_deg)
    end_heading = compass_heading(vehicle.yaw_end_deg)
    utc = options.sync == "utc" and times is not None
    radius = PX4_ACCEPTANCE_M if options.firmware == "px4" else 0.0

    takeoff_alt = layer if vehicle.start.on_ground else operating
    build.at(NAV_TAKEOFF, x0, y0, takeoff_alt, (0, 0, 0, start_heading), "take off")
    flight = instance.flight
    build.command(DO_CHANGE_SPEED, (SPEED_TYPE_GROUND, flight.horizontal_speed, -1, 0), "speed")
    if options.firmware == "ardupilot":  # PX4 would read these as horizontal speeds
        build.command(DO_CHANGE_SPEED, (SPEED_TYPE_CLIMB, flight.climb_rate, -1, 0), "climb")
        build.command(DO_CHANGE_SPEED, (SPEED_TYPE_DESCENT, flight.climb_rate, -1, 0), "descent")
    # no barrier at the start: a vehicle whose mission starts after a UTC start barrier's time
    # would wait a day for it (ArduPilot issue 8226)

    clock, departures = 0.0, []
    legs = [
        ((x0, y0, layer), "phase 1: to layer"),
        ((x1, y1, layer), "phase 2: horizontal"),
        ((x1, y1, operating), "phase 3: to operating altitude"),
    ]
    for k, ((x, y, up), note) in enumerate(legs):
        if times is None:
            hold = 0.0
        elif utc:
            hold = 1.0
        else:
            assert own is not None  # hold sync needs the vehicle's own durations
            clock += own[k]
            hold = max(1.0, math.floor(times[k + 1].at_s - clock + TIME_TOLERANCE_S))
        if k == 2 and vehicle.end.on_ground:
            build.at(NAV_LAND, x, y, 0.0, (0, 0, 0, start_heading), "phase 3: land at depot")
            departures.append(clock)
            return VehicleMission(
                vehicle.id, vehicle.role, home, home_local, build.items, departures, point
            )
        build.at(NAV_WAYPOINT, x, y, up, (hold, radius, 0, start_heading), note)
        clock += hold
        if utc:
            assert times is not None
            build.delay_until(times[k + 1])
            clock = times[k + 1].at_s
        departures.append(clock)
    if options.firmware == "ardupilot":
        build.command(CONDITION_YAW, (end_heading, YAW_RATE_DEG_S, 0, 0), "phase 4: yaw")
    build.at(NAV_LOITER_UNLIM, x1, y1, operating, (0, 0, 0, end_heading), "hold position")
    return VehicleMission(
        vehicle.id, vehicle.role, home, home_local, build.items, departures, point
    )


def start_position(
    mission: VehicleMission, vehicle: VehicleSpec, plan: PlanFile, origin_amsl: float
) -> tuple[tuple[float, float, float] | None, tuple[float, float, float] | None]:
    """(on the ground, in the air): where the vehicle is when its mission starts."""
    if vehicle.start.on_ground:
        return (*mission.home_local, mission.home.amsl - origin_amsl), None
    return None, (vehicle.start.x, vehicle.start.y, plan.operating_altitude_m)


def expected_durations(
    vehicle: VehicleSpec,
    plan: PlanFile,
    instance: Instance,
    frame: LocalFrame,
    options: MissionOptions,
    model: AutopilotModel,
) -> list[float]:
    """The vehicle's three phase durations (s) when ``model`` flies its mission."""
    draft = vehicle_mission(vehicle, plan, instance, frame, options, None)
    ground, air = start_position(draft, vehicle, plan, frame.origin.amsl)
    reached = reach_times(draft, model, ground, air)
    return [b - a for a, b in zip([0.0, *reached[:2]], reached[:3], strict=True)]
