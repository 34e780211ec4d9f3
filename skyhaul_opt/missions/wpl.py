"""QGC WPL 110 text (``.waypoints``), written by hand to the rules QGC and ArduPilot apply.

pymavlink's own ``save()`` writes 6 decimals of latitude; QGC and Mission Planner read 8, so
the file is formatted here: 12 TAB-separated fields, integer columns as integers, 8 decimals.
Row 0 is the home position (frame 0, AMSL), which QGC and ArduPilot never fly.
"""

from __future__ import annotations

from skyhaul_opt.missions.build import VehicleMission
from skyhaul_opt.missions.items import DECIMALS, FRAME_GLOBAL, NAV_WAYPOINT

HEADER = "QGC WPL 110"


def _number(value: float) -> str:
    return f"{value:.{DECIMALS}f}"


def _row(seq, current, frame, command, params, lat, lon, alt) -> str:
    fields = [str(int(seq)), str(int(current)), str(int(frame)), str(int(command))]
    fields += [_number(p) for p in params]
    fields += [_number(lat), _number(lon), _number(alt), "1"]
    return "\t".join(fields)


def wpl_text(mission: VehicleMission) -> str:
    """The ``.waypoints`` file of one vehicle."""
    home = mission.home
    rows = [
        HEADER,
        _row(0, 1, FRAME_GLOBAL, NAV_WAYPOINT, (0, 0, 0, 0), home.lat, home.lon, home.amsl),
    ]
    for seq, item in enumerate(mission.items, start=1):
        rows.append(
            _row(seq, 0, item.frame, item.command, item.params, item.lat, item.lon, item.alt)
        )
    return "\n".join(rows) + "\n"
