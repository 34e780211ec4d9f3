"""A strict reader of mission files, written to the QGC, ArduPilot and PX4 rules of MISSIONS.md.

It is independent of the writers (:mod:`.wpl`, :mod:`.qgc_plan`): it takes only text, and it
knows the rules, not the code that follows them. The exporter runs every file through it before
writing, and the tests run it on every exported file. pymavlink's loader is far more lenient
(it splits on any whitespace and accepts ``3.0`` as a frame), so it alone proves little.

Both readers return the items as :class:`ParsedItem` rows, the WPL home row included as
``seq 0``; a ``.plan`` has no home row, its ``plannedHomePosition`` is returned apart.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from typing import cast

from pymavlink.dialects.v20 import common as mavlink

from skyhaul_opt.errors import SkyhaulError

_INT = re.compile(r"^-?[0-9]+$")
_FLOAT = re.compile(r"^-?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?$")
POSITIONAL = {
    mavlink.MAV_CMD_NAV_WAYPOINT,
    mavlink.MAV_CMD_NAV_LOITER_UNLIM,
    mavlink.MAV_CMD_NAV_LAND,
    mavlink.MAV_CMD_NAV_TAKEOFF,
}
NAN_P4_ALLOWED = {
    mavlink.MAV_CMD_NAV_WAYPOINT,
    mavlink.MAV_CMD_NAV_LAND,
    mavlink.MAV_CMD_NAV_TAKEOFF,
}
ARDUPILOT, PX4 = 3, 12


class MissionFileError(SkyhaulError):
    """A mission file breaks a rule that QGC or an autopilot enforces."""

    exit_code = 4

    def __init__(self, source: str, where: str, problem: str) -> None:
        super().__init__(f"{source}: {where}: {problem}")


@dataclass(frozen=True)
class ParsedItem:
    """One mission item as read from a file."""

    seq: int
    current: int
    frame: int
    command: int
    params: tuple[float, float, float, float]
    x: float
    y: float
    z: float
    autocontinue: int


# the commands of MISSIONS.md ("Commands and frames")
KNOWN_COMMANDS = frozenset(
    {
        mavlink.MAV_CMD_NAV_TAKEOFF,
        mavlink.MAV_CMD_NAV_WAYPOINT,
        mavlink.MAV_CMD_NAV_LOITER_UNLIM,
        mavlink.MAV_CMD_CONDITION_YAW,
        mavlink.MAV_CMD_NAV_DELAY,
        mavlink.MAV_CMD_DO_CHANGE_SPEED,
        mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH,
        mavlink.MAV_CMD_NAV_LAND,
    }
)


def _check_item(item: ParsedItem, firmware: int, first: bool, fail) -> None:
    if item.command not in KNOWN_COMMANDS:
        fail(f"command {item.command} is not one MISSIONS.md lists")
    if item.command in POSITIONAL:
        if item.frame != mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT:
            fail(f"command {item.command} needs frame 3 (relative altitude), got {item.frame}")
    elif item.frame != mavlink.MAV_FRAME_MISSION:
        fail(f"command {item.command} has no position and needs frame 2, got {item.frame}")
    if first and item.command != mavlink.MAV_CMD_NAV_TAKEOFF:
        fail(f"the first item must be NAV_TAKEOFF (22), got {item.command}")
    for k, value in enumerate((*item.params, item.x, item.y, item.z), start=1):
        if math.isnan(value) and not (k == 4 and item.command in NAN_P4_ALLOWED):
            fail(f"param {k} is NaN, which ArduPilot rejects for command {item.command}")
        if math.isinf(value):
            fail(f"param {k} is infinite")
    if item.command in POSITIONAL and not (-90 <= item.x <= 90 and -180 <= item.y <= 180):
        fail(f"latitude/longitude out of range: {item.x}, {item.y}")
    if item.command == mavlink.MAV_CMD_NAV_WAYPOINT and not item.params[0] >= 1:
        fail(f"waypoint hold {item.params[0]} s: at least 1 s stops on the point")
    if firmware == PX4:
        if item.command == mavlink.MAV_CMD_CONDITION_YAW:
            fail("CONDITION_YAW (115): PX4 rejects the whole upload")
        if item.command == mavlink.MAV_CMD_NAV_DELAY and item.params[0] < 0:
            fail("NAV_DELAY to an absolute time: PX4 supports only relative delays")


def parse_wpl(text: str, source: str, firmware: int = ARDUPILOT) -> list[ParsedItem]:
    """Read a QGC WPL 110 file strictly; raise :class:`MissionFileError` at the first defect."""
    if firmware == PX4:
        raise MissionFileError(source, "file", "PX4 has no home row: use a .plan file")
    if "\r" in text:
        raise MissionFileError(source, "file", "carriage return: lines must end with \\n only")
    if not text.endswith("\n"):
        raise MissionFileError(source, "file", "no final newline")
    lines = text[:-1].split("\n")
    if lines[0] != "QGC WPL 110":
        raise MissionFileError(source, "line 1", f"must be exactly 'QGC WPL 110', got {lines[0]!r}")
    items: list[ParsedItem] = []
    for number, line in enumerate(lines[1:], start=2):

        def fail(problem: str, number: int = number) -> None:
            raise MissionFileError(source, f"line {number}", problem)

        if not line:
            fail("blank line")
        fields = line.split("\t")
        if len(fields) != 12:
            fail(f"{len(fields)} TAB-separated fields, expected 12")
        for k in (0, 1, 2, 3, 11):
            if not _INT.match(fields[k]):
                fail(f"field {k + 1} must be a plain integer, got {fields[k]!r}")
        for k in range(4, 11):
            if not _FLOAT.match(fields[k]):
                fail(f"field {k + 1} must be a finite decimal number, got {fields[k]!r}")
        ints = [int(fields[k]) for k in (0, 1, 2, 3, 11)]
        floats = [float(fields[k]) for k in range(4, 11)]
        item = ParsedItem(
            seq=ints[0],
            current=ints[1],
            frame=ints[2],
            command=ints[3],
            params=cast("tuple[float, float, float, float]", tuple(floats[:4])),  # 7 floats
            x=floats[4],
            y=floats[5],
            z=floats[6],
            autocontinue=ints[4],
        )
        if item.seq != len(items):
            fail(f"seq {item.seq}, expected {len(items)}")
        if item.autocontinue != 1:
            fail("autocontinue must be 1")
        if item.seq == 0:
            if (item.current, item.frame, item.command) != (1, 0, mavlink.MAV_CMD_NAV_WAYPOINT):
                fail("row 0 must be the home position: '0 1 0 16 0 0 0 0 lat lon amsl 1'")
        else:
            if item.current != 0:
                fail("only the home row is current")
            _check_item(item, firmware, item.seq == 1, fail)
        items.append(item)
    if len(items) < 2:
        raise MissionFileError(source, "file", "no mission items after the home row")
    return items


def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not JSON (Qt rejects it)")


def _require(document: dict, key: str, kind, where: str, source: str):
    if key not in document:
        raise MissionFileError(source, where, f"missing key {key!r}")
    value = document[key]
    if not isinstance(value, kind) or (isinstance(value, bool) and kind is not bool):
        raise MissionFileError(source, f"{where}.{key}", f"wrong type {type(value).__name__}")
    return value


def parse_plan(text: str, source: str) -> tuple[list[ParsedItem], list[float], dict]:
    """Read a QGC ``.plan`` strictly: items, the planned home ``[lat, lon, amsl]``, the fence."""
    try:
        document = json.loads(text, parse_constant=_reject_constant)
    except ValueError as exc:
        raise MissionFileError(source, "file", f"not strict JSON: {exc}") from None
    if not isinstance(document, dict):
        raise MissionFileError(source, "file", "top level must be an object")
    if _require(document, "fileType", str, "plan", source) != "Plan":
        raise MissionFileError(source, "fileType", "must be 'Plan'")
    if _require(document, "version", int, "plan", source) != 1:
        raise MissionFileError(source, "version", "must be 1")
    _require(document, "groundStation", str, "plan", source)
    mission = _require(document, "mission", dict, "plan", source)
    fence = _require(document, "geoFence", dict, "plan", source)
    rally = _require(document, "rallyPoints", dict, "plan", source)
    if _require(mission, "version", int, "mission", source) != 2:
        raise MissionFileError(source, "mission.version", "must be 2")
    firmware = _require(mission, "firmwareType", int, "mission", source)
    if firmware not in (ARDUPILOT, PX4):
        raise MissionFileError(source, "mission.firmwareType", f"3 or 12, got {firmware}")
    if _require(mission, "vehicleType", int, "mission", source) != 2:
        raise MissionFileError(source, "mission.vehicleType", "must be 2 (quadrotor)")
    for key in ("cruiseSpeed", "hoverSpeed"):
        if not _require(mission, key, (int, float), "mission", source) > 0:
            raise MissionFileError(source, f"mission.{key}", "must be > 0")
    if _require(mission, "globalPlanAltitudeMode", int, "mission", source) != 1:
        raise MissionFileError(source, "mission.globalPlanAltitudeMode", "must be 1 (relative)")
    home = _require(mission, "plannedHomePosition", list, "mission", source)
    if len(home) != 3 or not all(isinstance(v, (int, float)) for v in home):
        raise MissionFileError(source, "mission.plannedHomePosition", "must be [lat, lon, amsl]")
    raw_items = _require(mission, "items", list, "mission", source)
    items: list[ParsedItem] = []
    for k, raw in enumerate(raw_items):
        where = f"mission.items[{k}]"

        def fail(problem: str, where: str = where) -> None:
            raise MissionFileError(source, where, problem)

        if not isinstance(raw, dict) or raw.get("type") != "SimpleItem":
            fail("must be a SimpleItem")
        for key, kind in (("command", int), ("frame", int), ("params", list)):
            _require(raw, key, kind, where, source)
        if _require(raw, "autoContinue", bool, where, source) is not True:
            fail("autoContinue must be true")
        if _require(raw, "doJumpId", int, where, source) != k + 1:
            fail(f"doJumpId must be {k + 1}")
        params = raw["params"]
        if len(params) != 7 or not all(
            p is None or (isinstance(p, (int, float)) and not isinstance(p, bool)) for p in params
        ):
            fail("params must be 7 numbers or null")
        values = [math.nan if p is None else float(p) for p in params]
        item = ParsedItem(
            seq=k + 1,
            current=0,
            frame=raw["frame"],
            command=raw["command"],
            params=cast("tuple[float, float, float, float]", tuple(values[:4])),  # 7 values
            x=values[4],
            y=values[5],
            z=values[6],
            autocontinue=1,
        )
        _check_item(item, firmware, k == 0, fail)
        items.append(item)
    if not items:
        raise MissionFileError(source, "mission.items", "empty")
    if _require(fence, "version", int, "geoFence", source) != 2:
        raise MissionFileError(source, "geoFence.version", "must be 2")
    circles = _require(fence, "circles", list, "geoFence", source)
    _require(fence, "polygons", list, "geoFence", source)
    for k, circle in enumerate(circles):
        where = f"geoFence.circles[{k}]"
        inner = _require(circle, "circle", dict, where, source)
        centre = _require(inner, "center", list, where, source)
        radius = _require(inner, "radius", (int, float), where, source)
        _require(circle, "inclusion", bool, where, source)
        _require(circle, "version", int, where, source)
        if len(centre) != 2 or not radius > 0:
            raise MissionFileError(source, where, "needs center [lat, lon] and radius > 0")
    if _require(rally, "version", int, "rallyPoints", source) != 2:
        raise MissionFileError(source, "rallyPoints.version", "must be 2")
    for k, point in enumerate(_require(rally, "points", list, "rallyPoints", source)):
        numbers = isinstance(point, list) and len(point) == 3
        numbers = numbers and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in point
        )
        if not numbers or not (-90 <= point[0] <= 90 and -180 <= point[1] <= 180):
            raise MissionFileError(
                source, f"rallyPoints.points[{k}]", "must be [lat, lon, alt] (degrees, m)"
            )
    return items, [float(v) for v in home], fence


def parse_rally(text: str, source: str) -> list[tuple[float, float, float]]:
    """The rally points ``(lat, lon, alt above home)`` of a ``.plan`` (read strictly first)."""
    parse_plan(text, source)
    points = json.loads(text)["rallyPoints"]["points"]
    return [(float(p[0]), float(p[1]), float(p[2])) for p in points]
