"""MAVLink mission items: commands, frames and the compass heading of a yaw.

Constants come from pymavlink's generated ``common`` dialect, so a command number is never
typed by hand. An item keeps the local ``(east, north, up)`` position it was made from, so that
tests can convert the written latitude and longitude back and compare.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import SupportsFloat

from pymavlink.dialects.v20 import common as mavlink

NAV_WAYPOINT = mavlink.MAV_CMD_NAV_WAYPOINT  # 16
NAV_LOITER_UNLIM = mavlink.MAV_CMD_NAV_LOITER_UNLIM  # 17
NAV_LAND = mavlink.MAV_CMD_NAV_LAND  # 21
NAV_TAKEOFF = mavlink.MAV_CMD_NAV_TAKEOFF  # 22
NAV_DELAY = mavlink.MAV_CMD_NAV_DELAY  # 93
CONDITION_YAW = mavlink.MAV_CMD_CONDITION_YAW  # 115
DO_CHANGE_SPEED = mavlink.MAV_CMD_DO_CHANGE_SPEED  # 178
NAV_RALLY_POINT = mavlink.MAV_CMD_NAV_RALLY_POINT  # 5100: in the rally list, not the mission

FRAME_GLOBAL = mavlink.MAV_FRAME_GLOBAL  # 0: the home row of a WPL file (AMSL)
FRAME_MISSION = mavlink.MAV_FRAME_MISSION  # 2: items without a position
FRAME_RELATIVE_ALT = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT  # 3: every positional item

POSITIONAL = frozenset({NAV_WAYPOINT, NAV_LOITER_UNLIM, NAV_LAND, NAV_TAKEOFF})
SPEED_TYPE_GROUND = 1  # DO_CHANGE_SPEED p1
SPEED_TYPE_CLIMB = 2  # ArduCopter only: PX4 reads every type as a horizontal speed
SPEED_TYPE_DESCENT = 3
DECIMALS = 8  # lat/lon/param precision written to files (1e-8 deg is about 1 mm)


def compass_heading(yaw_deg: float) -> float:
    """Compass heading (degrees clockwise from north, ``[0, 360)``) of an ENU yaw in degrees.

    The configuration's yaw is the airframe's reference axis, from which the radios' mounting
    offsets are measured; the autopilot's heading is that axis (the nose).
    """
    heading = (90.0 - yaw_deg) % 360.0
    return 0.0 if heading >= 360.0 - 1e-9 else heading


@dataclass(frozen=True)
class MissionItem:
    """One mission item, as rounded for the file.

    Attributes
    ----------
    command, frame
        MAVLink command and frame numbers.
    params
        ``p1..p4``.
    lat, lon, alt
        ``x, y, z``: degrees and metres above the vehicle's home for frame 3; zero for frame 2.
    local
        The ``(east, north, up)`` metres above the GS take-off point the item was made from
        (``None`` for non-positional items).
    note
        What the item is for (phase), for the manifest and for people reading the code.
    """

    command: int
    frame: int
    params: tuple[float, float, float, float]
    lat: float = 0.0
    lon: float = 0.0
    alt: float = 0.0
    local: tuple[float, float, float] | None = None
    note: str = ""

    @property
    def positional(self) -> bool:
        """Whether the item carries a position."""
        return self.command in POSITIONAL


def rounded(value: SupportsFloat) -> float:
    """A value as written to a file (``DECIMALS`` decimals), so that files and items agree."""
    out = round(float(value), DECIMALS)
    return 0.0 if out == 0 else out
