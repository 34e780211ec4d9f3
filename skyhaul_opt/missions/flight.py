"""Fly the missions as written: the timed trajectory each file makes its vehicle follow.

The export checks these trajectories, not only the plan's, with the independent safety checker:
the files are what the vehicles fly. A model (:mod:`.autopilot`) gives the speeds: the plan's
own, the firmware's defaults, or the vehicle's parameters. The items change them as the
firmware would: ``DO_CHANGE_SPEED`` sets the horizontal speed where the firmware honours it,
and the climb or descent speed where it honours those types (ArduCopter; PX4 reads every type
as a horizontal speed). A leg with both a horizontal and a vertical part takes the longer of
the two; ``NAV_TAKEOFF`` climbs where the vehicle stands at the firmware's take-off speed;
``NAV_LAND`` descends where it is; a waypoint counts as reached within the acceptance radius
(the item's ``param2`` where the firmware reads it), so its hold starts then, and a vehicle
whose hold ends before it got there leaves from where it is; ``NAV_DELAY`` waits for its
barrier. A vehicle's mission starts ``skew_s`` after the plan's t = 0 (all at the same moment
with hold sync, at the start time with UTC sync, up to a start skew late). A vehicle that
reaches a UTC barrier after its time is reported: ArduPilot would wait for the same time the
next day.
"""

from __future__ import annotations

import datetime as dt
import math

import numpy as np

from skyhaul_opt.missions.autopilot import AutopilotModel
from skyhaul_opt.missions.items import (
    DO_CHANGE_SPEED,
    NAV_DELAY,
    NAV_LAND,
    NAV_LOITER_UNLIM,
    NAV_TAKEOFF,
    NAV_WAYPOINT,
    SPEED_TYPE_CLIMB,
    SPEED_TYPE_DESCENT,
)

LATE_TOLERANCE_S = 1e-6
SECONDS_PER_DAY = 86400


class LateAtBarrierError(Exception):
    """A vehicle reaches a UTC barrier after its time."""


def _delay_seconds(params, start: dt.datetime | None) -> float:
    """Seconds after the start of a ``NAV_DELAY`` to the UTC hour, minute and second."""
    if start is None:
        raise ValueError("a UTC NAV_DELAY needs the start time")
    hour, minute, second = (round(v) for v in params[1:4])
    target = hour * 3600 + minute * 60 + second
    begin = start.hour * 3600 + start.minute * 60 + start.second + start.microsecond / 1e6
    return (target - begin) % SECONDS_PER_DAY


class _Flight:
    """A vehicle's position and clock as it flies its items."""

    def __init__(self, model: AutopilotModel, here: np.ndarray, t: float) -> None:
        self.model = model
        self.speed = model.horizontal_mps
        self.up, self.down = model.climb_mps, model.descent_mps
        self.here, self.t = here, t
        self.rows = [(t, *here)]
        self.reached: list[float] = []  # when each waypoint (and a landing) counts as reached

    def leg_seconds(self, target: np.ndarray) -> float:
        step = target - self.here
        vertical = float(step[2])
        rate = self.up if vertical > 0 else self.down
        return max(float(np.hypot(*step[:2])) / self.speed, abs(vertical) / rate)

    def go(self, target: np.ndarray) -> None:
        self.t += self.leg_seconds(target)
        self.here = target
        self.rows.append((self.t, *target))

    def change_speed(self, params) -> None:
        kind, value = params[0], params[1]
        if value <= 0:
            return  # -1: no change (ArduCopter); PX4 resets to its default, the model's value
        vertical = self.model.firmware == "ardupilot" and self.model.vertical_speed_items
        if vertical and round(kind) == SPEED_TYPE_CLIMB:
            self.up = value
        elif vertical and round(kind) == SPEED_TYPE_DESCENT:
            self.down = value
        elif self.model.speed_items:
            self.speed = value

    def take_off(self, altitude: float) -> None:
        height = altitude - float(self.here[2])
        if height <= 0:
            return  # already above: nothing to climb
        self.t += self.model.takeoff_seconds(height)
        self.here = np.array([self.here[0], self.here[1], altitude])
        self.rows.append((self.t, *self.here))

    def waypoint(self, target: np.ndarray, hold: float, item_radius: float) -> None:
        """Fly to ``target``, count it reached within the acceptance radius, hold, leave."""
        radius = self.model.acceptance_m
        if self.model.item_radius and item_radius > 0:
            radius = item_radius
        start, begin = self.here, self.t
        total = self.leg_seconds(target)
        horizontal = float(np.hypot(*(target - start)[:2]))
        rate = self.up if target[2] > start[2] else self.down
        vertical = abs(float((target - start)[2])) / rate
        reached = max(max(horizontal - radius, 0.0) / self.speed, vertical) if total > 0 else 0.0
        self.reached.append(begin + reached)
        leave = begin + reached + hold
        if leave >= begin + total:
            self.rows.append((begin + total, *target))
            self.here, self.t = target, leave
        else:  # the hold ends on the way: it leaves from where it is
            share = (leave - begin) / total
            self.here, self.t = start + share * (target - start), leave
        self.rows.append((self.t, *self.here))

    def wait_until(self, release: float) -> None:
        self.t = release
        self.rows.append((self.t, *self.here))


def _fly(mission, model, start_ground, start_air, start_utc, skew_s) -> _Flight:
    here = np.array(start_ground if start_ground is not None else start_air, dtype=float)
    flight = _Flight(model, here, float(skew_s))
    for item in mission.items:
        if item.command == NAV_TAKEOFF:
            flight.take_off(item.local[2])
        elif item.command == DO_CHANGE_SPEED:
            flight.change_speed(item.params)
        elif item.command == NAV_WAYPOINT:
            flight.waypoint(np.array(item.local, dtype=float), item.params[0], item.params[1])
        elif item.command == NAV_LOITER_UNLIM:
            flight.go(np.array(item.local, dtype=float))
        elif item.command == NAV_LAND:
            flight.go(np.array([item.local[0], item.local[1], 0.0]))
            flight.reached.append(flight.t)
            break
        elif item.command == NAV_DELAY and item.params[0] < 0:
            release = _delay_seconds(item.params, start_utc)
            if flight.t > release + LATE_TOLERANCE_S:
                raise LateAtBarrierError(
                    f"{mission.vehicle} reaches the barrier at t = {flight.t:.1f} s, after its"
                    f" time (t = {release:.0f} s)"
                )
            flight.wait_until(release)
    return flight


def reach_times(
    mission,
    model: AutopilotModel,
    start_ground: tuple[float, float, float] | None,
    start_air: tuple[float, float, float] | None,
) -> list[float]:
    """When each waypoint (and a landing) of ``mission`` counts as reached, flown by ``model``.

    The builder gives it a mission whose holds are zero to learn each leg's duration.
    """
    return _fly(mission, model, start_ground, start_air, None, 0.0).reached


def flown_trajectory(
    mission,
    model: AutopilotModel,
    start_ground: tuple[float, float, float] | None,
    start_air: tuple[float, float, float] | None,
    start_utc: dt.datetime | None = None,
    skew_s: float = 0.0,
) -> np.ndarray:
    """Rows ``(t, x, y, z)`` (local metres, z above the GS take-off point) of one mission.

    Parameters
    ----------
    mission
        A :class:`~skyhaul_opt.missions.build.VehicleMission`.
    model
        How the vehicle flies (:mod:`.autopilot`).
    start_ground, start_air
        Where the vehicle is when its mission starts: on the ground (at its home, ``z`` the
        home's elevation above the origin) or in the air; exactly one is given.
    start_utc
        The UTC time of t = 0 (for ``NAV_DELAY`` items).
    skew_s
        How late after t = 0 this vehicle's mission starts.

    Raises
    ------
    LateAtBarrierError
        When the vehicle reaches a UTC barrier after its time.
    """
    flight = _fly(mission, model, start_ground, start_air, start_utc, skew_s)
    rows = np.array(flight.rows)
    if not np.all(np.isfinite(rows)) or math.isinf(flight.t):
        raise ValueError(f"{mission.vehicle}: the flown trajectory is not finite")
    return rows
