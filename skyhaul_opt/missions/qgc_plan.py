"""QGroundControl ``.plan`` files (JSON): mission, geofence and the vehicle's rally point.

QGC rejects a plan without all three top-level sections, and Qt's JSON reader rejects NaN, so
the document is complete and written with ``allow_nan=False``. The geofence is one inclusion
circle that covers the vehicle's home, every waypoint and its rally point, plus a margin.
"""

from __future__ import annotations

import json
import math

from skyhaul_opt.instance.geodesy import LocalFrame
from skyhaul_opt.missions.build import VehicleMission
from skyhaul_opt.missions.items import rounded

FIRMWARE_TYPE = {"ardupilot": 3, "px4": 12}  # MAV_AUTOPILOT_ARDUPILOTMEGA, MAV_AUTOPILOT_PX4
VEHICLE_TYPE_QUADROTOR = 2
ALTITUDE_MODE_RELATIVE = 1


def fence_circle(
    mission: VehicleMission, frame: LocalFrame, margin_m: float
) -> tuple[float, float, float]:
    """Centre (lat, lon) and radius (m) of an inclusion circle around home and all waypoints."""
    points = [mission.home_local] + [i.local[:2] for i in mission.items if i.local is not None]
    if mission.rally is not None and mission.rally.local is not None:
        points.append(mission.rally.local[:2])
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    cx, cy = (min(xs) + max(xs)) / 2.0, (min(ys) + max(ys)) / 2.0
    radius = max(math.dist((cx, cy), p) for p in points) + margin_m
    lat, lon = frame.to_geodetic(cx, cy)
    return rounded(lat), rounded(lon), round(radius, 2)


def plan_document(
    mission: VehicleMission,
    frame: LocalFrame,
    firmware: str,
    speed_mps: float,
    fence_margin_m: float,
) -> dict:
    """The ``.plan`` document of one vehicle."""
    items = [
        {
            "type": "SimpleItem",
            "command": item.command,
            "frame": item.frame,
            "params": [*item.params, item.lat, item.lon, item.alt],
            "autoContinue": True,
            "doJumpId": seq,
        }
        for seq, item in enumerate(mission.items, start=1)
    ]
    lat, lon, radius = fence_circle(mission, frame, fence_margin_m)
    home = mission.home
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "mission": {
            "version": 2,
            "firmwareType": FIRMWARE_TYPE[firmware],
            "vehicleType": VEHICLE_TYPE_QUADROTOR,
            "cruiseSpeed": speed_mps,
            "hoverSpeed": speed_mps,
            "globalPlanAltitudeMode": ALTITUDE_MODE_RELATIVE,
            "plannedHomePosition": [home.lat, home.lon, home.amsl],
            "items": items,
        },
        "geoFence": {
            "version": 2,
            "circles": [
                {
                    "circle": {"center": [lat, lon], "radius": radius},
                    "inclusion": True,
                    "version": 1,
                }
            ],
            "polygons": [],
        },
        "rallyPoints": {
            "version": 2,
            "points": []
            if mission.rally is None
            else [[mission.rally.lat, mission.rally.lon, mission.rally.alt]],
        },
    }


def plan_text(document: dict) -> str:
    """The JSON text of a ``.plan`` document (no NaN, ever)."""
    return json.dumps(document, indent=2, allow_nan=False) + "\n"
