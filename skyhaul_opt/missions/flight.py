"""Fly the missions as written: the timed trajectory each file makes its vehicle follow.

The export checks these trajectories, not only the plan's, with the independent safety checker:
the files are what the vehicles fly. The model is the one the plan assumes: straight legs at
the instance's horizontal speed and climb rate (a leg with both a horizontal and a vertical
part takes the longer of the two), a waypoint's hold, ``NAV_TAKEOFF`` climbing where the
vehicle stands, ``NAV_LAND`` descending where it is, ``NAV_DELAY`` waiting for its barrier
(all missions start at the plan's t = 0: at the same moment with hold sync, at the start time
with UTC sync). A vehicle that reaches a UTC barrier after its time is reported: ArduPilot
would wait for the same time the next day.
"""

from __future__ import annotations

import datetime as dt

import numpy as np

from skyhaul_opt.instance.model import Instance
from skyhaul_opt.missions.items import (
    NAV_DELAY,
    NAV_LAND,
    NAV_LOITER_UNLIM,
    NAV_TAKEOFF,
    NAV_WAYPOINT,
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


def flown_trajectory(
    mission,
    instance: Instance,
    start_ground: tuple[float, float, float] | None,
    start_air: tuple[float, float, float] | None,
    start_utc: dt.datetime | None = None,
) -> np.ndarray:
    """Rows ``(t, x, y, z)`` (local metres, z above the GS take-off point) of one mission.

    Parameters
    ----------
    mission
        A :class:`~skyhaul_opt.missions.build.VehicleMission`.
    instance
        Gives the speeds.
    start_ground, start_air
        Where the vehicle is when its mission starts: on the ground (at its home, ``z`` the
        home's elevation above the origin) or in the air; exactly one is given.
    start_utc
        The UTC time of t = 0 (for ``NAV_DELAY`` items).

    Raises
    ------
    LateAtBarrierError
        When the vehicle reaches a UTC barrier after its time.
    """
    speed, climb = instance.flight.horizontal_speed, instance.flight.climb_rate
    here = np.array(start_ground if start_ground is not None else start_air, dtype=float)
    t = 0.0
    rows = [(t, *here)]

    def go(target: np.ndarray) -> None:
        nonlocal t, here
        step = target - here
        t += max(float(np.hypot(*step[:2])) / speed, abs(float(step[2])) / climb)
        here = target
        rows.append((t, *here))

    for item in mission.items:
        if item.command == NAV_TAKEOFF:
            go(np.array([here[0], here[1], max(here[2], item.local[2])]))
        elif item.command in (NAV_WAYPOINT, NAV_LOITER_UNLIM):
            go(np.array(item.local, dtype=float))
            if item.command == NAV_WAYPOINT:
                t += item.params[0]
                rows.append((t, *here))
        elif item.command == NAV_LAND:
            go(np.array([item.local[0], item.local[1], 0.0]))
            break
        elif item.command == NAV_DELAY and item.params[0] < 0:
            release = _delay_seconds(item.params, start_utc)
            if t > release + LATE_TOLERANCE_S:
                raise LateAtBarrierError(
                    f"{mission.vehicle} reaches the barrier at t = {t:.1f} s, after its time"
                    f" (t = {release:.0f} s)"
                )
            t = release
            rows.append((t, *here))
    return np.array(rows)
