"""Loopback MAVLink: exported missions go through real clients into a vehicle and back.

The exp3 migration (and a from-the-ground start) is exported with the public API as QGC
``.plan`` files for PX4 and ArduPilot and as ``.waypoints`` files, then sent over UDP on
127.0.0.1 to :class:`~loopback_vehicle.LoopbackVehicle`, a pymavlink vehicle speaking the
MAVLink mission protocol:

* every ``.plan`` through MAVSDK (the native ``mavsdk`` binding, v4): its MissionRaw plugin
  imports the file, uploads mission, geofence and rally points, and downloads them again;
* every ``.waypoints`` file through pymavlink's ``MAVWPLoader`` and a pymavlink client.

What the vehicle stored is compared item by item with the file's own numbers (parsed here,
not by the client): command and frame exactly, params and z to float32, latitude and
longitude to the int32 1e-7 degree grid. Every network wait has a timeout of a few seconds,
and each vehicle's thread has a deadline, so no test can hang.
"""

from __future__ import annotations

import json
import math
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import astuple, dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest
from pymavlink import mavwp
from pymavlink.dialects.v20 import common as mavlink

import skyhaul_opt as sk

from .loopback_vehicle import (
    FENCE,
    GLOBAL_FRAMES,
    MISSION,
    RALLY,
    LoopbackVehicle,
    MissionClient,
    MissionError,
    MissionItemInt,
    item_from_mission_item,
)

ROOT = Path(__file__).resolve().parents[2]
TIMEOUT_S = 5.0  # any single network wait
VEHICLE_DEADLINE_S = 30.0  # a vehicle thread never outlives this
PLANS = ["migration", "ground"]
FIRMWARES = ["px4", "ardupilot"]
KIND_NAMES = {MISSION: "mission", FENCE: "geofence", RALLY: "rally"}


# -- the exported files ------------------------------------------------------------------


@pytest.fixture(scope="module")
def exported(tmp_path_factory: pytest.TempPathFactory) -> dict[tuple[str, str], list[Path]]:
    """Exported files by (plan, kind): kind "plan-px4", "plan-ardupilot" or "wpl"."""
    after = sk.read_instance(ROOT / "instances/paper/exp3-after.json")
    before = sk.read_instance(ROOT / "instances/paper/exp3-before.json")
    old, new = sk.solve(before).configuration, sk.solve(after).configuration
    plans = {
        "migration": sk.plan_migration(after, old, new),
        "ground": sk.plan_migration(after, None, new),
    }
    kinds = {
        "plan-px4": ("plan", sk.MissionOptions(firmware="px4")),
        "plan-ardupilot": ("plan", sk.MissionOptions(firmware="ardupilot")),
        "wpl": ("wpl", sk.MissionOptions(firmware="ardupilot")),
    }
    files: dict[tuple[str, str], list[Path]] = {}
    for which, plan in plans.items():
        folder = tmp_path_factory.mktemp(which)
        sk.write_plan(plan, folder / "plan.json")
        plan_file = sk.read_plan(folder / "plan.json")
        for kind, (file_format, options) in kinds.items():
            out = folder / kind
            out.mkdir()
            export = sk.export_missions(after, plan_file, file_format, options)
            assert export.files, f"{which}/{kind}: nothing exported"
            for name, text in export.files.items():
                (out / name).write_text(text, encoding="utf-8")
            files[which, kind] = [out / name for name in export.files]
    return files


# -- what a file says, parsed here (not by the client under test) --------------------------


@dataclass(frozen=True)
class FileItem:
    """One item as its file writes it: degrees for latitude and longitude."""

    frame: int
    command: int
    current: int
    autocontinue: int
    params: tuple[float, float, float, float]
    x: float
    y: float
    z: float


def plan_items(text: str, firmware: str) -> dict[int, list[FileItem]]:
    """Mission, fence and rally items a vehicle must hold after a MAVSDK upload of a .plan.

    MAVSDK (``mission_import.cpp``) marks the first item of each list current, turns fence
    circles and polygons into FENCE items in ``MAV_FRAME_GLOBAL`` and rally points into
    ``NAV_RALLY_POINT`` items in ``MAV_FRAME_GLOBAL_RELATIVE_ALT``; for ArduPilot it puts
    the planned home first, as a ``NAV_WAYPOINT`` in ``MAV_FRAME_GLOBAL_INT`` that is not
    current, because ArduPilot keeps home at seq 0.
    """
    doc = json.loads(text)
    mission = [
        FileItem(
            item["frame"],
            item["command"],
            int(seq == 0),
            int(item["autoContinue"]),
            tuple(_number(p) for p in item["params"][:4]),
            *(_number(p) for p in item["params"][4:7]),
        )
        for seq, item in enumerate(doc["mission"]["items"])
    ]
    assert all(item["type"] == "SimpleItem" for item in doc["mission"]["items"])
    if firmware == "ardupilot":
        lat, lon, alt = doc["mission"]["plannedHomePosition"]
        home = FileItem(
            mavlink.MAV_FRAME_GLOBAL_INT,
            mavlink.MAV_CMD_NAV_WAYPOINT,
            0,
            1,
            (0.0,) * 4,
            lat,
            lon,
            alt,
        )
        mission.insert(0, home)
    fence: list[FileItem] = []
    for polygon in doc["geoFence"]["polygons"]:
        command = (
            mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION
            if polygon.get("inclusion", True)
            else mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION
        )
        size = float(len(polygon["polygon"]))
        fence += [
            FileItem(mavlink.MAV_FRAME_GLOBAL, command, 0, 0, (size, 0.0, 0.0, 0.0), lat, lon, 0.0)
            for lat, lon in polygon["polygon"]
        ]
    for circle in doc["geoFence"]["circles"]:
        command = (
            mavlink.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION
            if circle["inclusion"]
            else mavlink.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION
        )
        lat, lon = circle["circle"]["center"]
        radius = float(circle["circle"]["radius"])
        fence.append(
            FileItem(
                mavlink.MAV_FRAME_GLOBAL, command, 0, 0, (radius, 0.0, 0.0, 0.0), lat, lon, 0.0
            )
        )
    rally = [
        FileItem(
            mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
            mavlink.MAV_CMD_NAV_RALLY_POINT,
            0,
            0,
            (0.0,) * 4,
            lat,
            lon,
            alt,
        )
        for lat, lon, alt in doc["rallyPoints"]["points"]
    ]
    for items in (fence, rally):
        if items:
            items[0] = FileItem(*astuple(items[0])[:2], 1, *astuple(items[0])[3:])
    return {MISSION: mission, FENCE: fence, RALLY: rally}


def wpl_items(text: str) -> list[FileItem]:
    """Every row of a QGC WPL 110 file, home row included, from its tab-separated fields."""
    lines = text.splitlines()
    assert lines[0] == "QGC WPL 110"
    items = []
    for seq, line in enumerate(lines[1:]):
        fields = line.split("\t")
        assert len(fields) == 12 and int(fields[0]) == seq, line
        current, frame, command = (int(f) for f in fields[1:4])
        p1, p2, p3, p4, x, y, z = (float(f) for f in fields[4:11])
        items.append(FileItem(frame, command, current, int(fields[11]), (p1, p2, p3, p4), x, y, z))
    return items


def _number(value: float | None) -> float:
    """A .plan number; QGC writes NaN as null."""
    return math.nan if value is None else float(value)


def _float32(value: float) -> float:
    return float(np.float32(value))


def _same(a: float, b: float) -> bool:
    return (math.isnan(a) and math.isnan(b)) or a == b


def assert_holds(got: list[MissionItemInt], want: list[FileItem], mission_type: int, what: str):
    """The vehicle's items are the file's, to float32 / int32 precision, in order."""
    assert len(got) == len(want), f"{what}: {len(got)} items stored, the file has {len(want)}"
    for seq, (item, file_item) in enumerate(zip(got, want, strict=True)):
        where = f"{what} item {seq}"
        assert (item.seq, item.mission_type) == (seq, mission_type), where
        assert (item.command, item.frame) == (file_item.command, file_item.frame), where
        assert (item.current, item.autocontinue) == (file_item.current, file_item.autocontinue), (
            where
        )
        got_floats = (item.param1, item.param2, item.param3, item.param4, item.z)
        want_floats = (*file_item.params, file_item.z)
        for name, a, b in zip(
            ("param1", "param2", "param3", "param4", "z"), got_floats, want_floats, strict=True
        ):
            assert _same(a, _float32(b)), f"{where}: {name} {a!r} is not float32({b!r})"
        if item.frame in GLOBAL_FRAMES:  # degrees * 1e7 on the int32 grid: within half a step
            assert abs(item.x - file_item.x * 1e7) <= 0.5 + 1e-6, f"{where}: x {item.x}"
            assert abs(item.y - file_item.y * 1e7) <= 0.5 + 1e-6, f"{where}: y {item.y}"
        else:
            assert item.frame == mavlink.MAV_FRAME_MISSION, f"{where}: frame {item.frame}"
            assert (item.x, item.y) == (int(file_item.x), int(file_item.y)), where


def assert_identical(got: list[MissionItemInt], want: list[MissionItemInt], what: str) -> None:
    """Field-by-field equality (NaN equal to NaN): what went over the wire came back."""
    assert len(got) == len(want), f"{what}: {len(got)} items, expected {len(want)}"
    for seq, (a, b) in enumerate(zip(got, want, strict=True)):
        same = all(_same(x, y) for x, y in zip(astuple(a), astuple(b), strict=True))
        assert same, f"{what} item {seq}: {a} != {b}"


# -- MAVSDK ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def mavsdk() -> ModuleType:
    """The native MAVSDK binding (``mavsdk`` >= 4), or a skip when it cannot run here.

    Skips only when the package is missing, is the older gRPC one (< 4, another API), or
    its bundled ``libcmavsdk`` does not load on this machine.
    """
    try:
        return pytest.importorskip("mavsdk", minversion="4.0")
    except Exception as error:  # mavsdk.exceptions.LibraryNotFoundError, raised on import
        if type(error).__name__ != "LibraryNotFoundError":
            raise
        pytest.skip(f"MAVSDK's bundled libcmavsdk does not load here: {error}")


@contextmanager
def mavsdk_mission_raw(mavsdk: ModuleType, vehicle: LoopbackVehicle) -> Iterator[Any]:
    """MAVSDK as a ground station connected to the vehicle; yields its MissionRaw plugin."""
    from mavsdk.plugins import mission_raw

    configuration = mavsdk.Configuration.create_with_component_type(
        mavsdk.ComponentType.GROUND_STATION
    )
    with mavsdk.Mavsdk(configuration) as client:
        # udpout: MAVSDK sends first (its heartbeats), the vehicle answers the sender
        result = client.add_any_connection(f"udpout://127.0.0.1:{vehicle.port}")
        assert result == mavsdk.ConnectionResult.SUCCESS, result
        system = client.first_autopilot(TIMEOUT_S)
        assert system is not None, f"MAVSDK saw no autopilot; vehicle got {vehicle.received()}"
        expected = {"px4": mavsdk.Autopilot.PX4, "ardupilot": mavsdk.Autopilot.ARDUPILOT}
        assert system.autopilot_type() == expected[vehicle.autopilot]
        yield mission_raw.MissionRaw(system)


def call(start: Callable[[Callable[..., None]], None], what: str) -> tuple[Any, ...]:
    """Run one MAVSDK ``*_async`` call and wait (bounded) for its callback's arguments."""
    done = threading.Event()
    answer: list[tuple[Any, ...]] = []

    def callback(*args: Any) -> None:
        answer.append(args)
        done.set()

    start(callback)
    if not done.wait(TIMEOUT_S):
        pytest.fail(f"MAVSDK {what}: no result within {TIMEOUT_S} s")
    return answer[0]


def succeeded(result: Any, what: str) -> None:
    assert result.name == "SUCCESS", f"MAVSDK {what}: {result.name}"


@pytest.mark.parametrize("which", PLANS)
@pytest.mark.parametrize("firmware", FIRMWARES)
def test_mavsdk_uploads_every_plan_and_downloads_it_unchanged(mavsdk, exported, firmware, which):
    """MAVSDK's MissionRaw imports each exported .plan, and the vehicle stores the file.

    Proves, for PX4 and ArduPilot files of both plans: MAVSDK's QGC importer reads every
    exported file; its mission, geofence and rally items are the file's numbers (with the
    planned home prepended for ArduPilot, as MAVSDK does); the vehicle stores exactly what
    MAVSDK sent through the MISSION_COUNT / MISSION_REQUEST_INT / MISSION_ITEM_INT /
    MISSION_ACK handshake for each mission type; MAVSDK's download of each type, and a
    second client's (pymavlink) download, equal the upload field by field.
    """
    files = exported[which, f"plan-{firmware}"]
    with (
        LoopbackVehicle(firmware, deadline_s=VEHICLE_DEADLINE_S) as vehicle,
        mavsdk_mission_raw(mavsdk, vehicle) as raw,
        MissionClient(vehicle.address, timeout_s=TIMEOUT_S) as other,
    ):
        other.connect()
        for uploads, path in enumerate(files, start=1):
            text = path.read_text(encoding="utf-8")
            want = plan_items(text, firmware)
            assert want[MISSION] and want[FENCE] and want[RALLY], f"{path.name} lacks a part"
            data = raw.import_qgroundcontrol_mission(str(path))
            imported = {
                MISSION: [MissionItemInt.from_fields(i) for i in data.mission_items],
                FENCE: [MissionItemInt.from_fields(i) for i in data.geofence_items],
                RALLY: [MissionItemInt.from_fields(i) for i in data.rally_items],
            }
            for kind, items in imported.items():
                assert_holds(
                    items, want[kind], kind, f"{path.name}: MAVSDK import {KIND_NAMES[kind]}"
                )
            starts = {
                MISSION: (raw.upload_mission_async, data.mission_items),
                FENCE: (raw.upload_geofence_async, data.geofence_items),
                RALLY: (raw.upload_rally_points_async, data.rally_items),
            }
            for kind, (upload, items) in starts.items():
                succeeded(call(lambda cb, u=upload, i=items: u(i, cb), "upload")[0], "upload")
                assert vehicle.wait_for_upload(kind, uploads, TIMEOUT_S)
                stored = vehicle.items(kind)
                assert_identical(stored, imported[kind], f"{path.name}: vehicle {KIND_NAMES[kind]}")
                assert_holds(stored, want[kind], kind, f"{path.name}: vehicle {KIND_NAMES[kind]}")
            downloads = {
                MISSION: raw.download_mission_async,
                FENCE: raw.download_geofence_async,
                RALLY: raw.download_rallypoints_async,
            }
            for kind, download in downloads.items():
                result, items, _ = call(lambda cb, d=download: d(cb), "download")
                succeeded(result, "download")
                got = [MissionItemInt.from_fields(i) for i in items]
                assert_identical(
                    got, imported[kind], f"{path.name}: MAVSDK download {KIND_NAMES[kind]}"
                )
                mine = other.download(kind)
                assert_identical(
                    mine, imported[kind], f"{path.name}: pymavlink download {KIND_NAMES[kind]}"
                )
        acked = vehicle.wait_until(lambda: len(vehicle.download_acks()) == 6 * len(files))
        assert acked, vehicle.download_acks()
        assert all(ack == mavlink.MAV_MISSION_ACCEPTED for _, ack in vehicle.download_acks())
        assert vehicle.errors() == []
        assert vehicle.running, vehicle.stop_reason


@pytest.mark.parametrize("firmware", FIRMWARES)
def test_mavsdk_clear_mission_reaches_the_vehicle(mavsdk, exported, firmware):
    """MAVSDK's clear_mission empties the vehicle's mission and leaves fence and rally.

    For PX4 MAVSDK sends MISSION_CLEAR_ALL (MISSION type), which the vehicle acknowledges
    and executes; for ArduPilot MAVSDK instead uploads its one-item placeholder mission
    (``empty_item`` in ``mission_raw_impl.cpp``), which the vehicle stores.
    """
    path = exported["migration", f"plan-{firmware}"][0]
    with (
        LoopbackVehicle(firmware, deadline_s=VEHICLE_DEADLINE_S) as vehicle,
        mavsdk_mission_raw(mavsdk, vehicle) as raw,
    ):
        data = raw.import_qgroundcontrol_mission(str(path))
        succeeded(call(lambda cb: raw.upload_mission_async(data.mission_items, cb), "up")[0], "up")
        succeeded(
            call(lambda cb: raw.upload_geofence_async(data.geofence_items, cb), "up")[0], "up"
        )
        assert vehicle.wait_for_upload(FENCE, 1, TIMEOUT_S)
        succeeded(call(raw.clear_mission_async, "clear_mission")[0], "clear_mission")
        assert len(vehicle.items(FENCE)) == len(data.geofence_items)
        if firmware == "px4":
            assert vehicle.received()["MISSION_CLEAR_ALL"] >= 1
            assert vehicle.items(MISSION) == []
        else:
            assert vehicle.wait_for_upload(MISSION, 2, TIMEOUT_S)
            (placeholder,) = vehicle.items(MISSION)
            assert (placeholder.seq, placeholder.command, placeholder.current) == (0, 16, 1)
        result, items, _ = call(raw.download_mission_async, "download")
        succeeded(result, "download")
        assert len(items) == len(vehicle.items(MISSION))


# -- pymavlink ---------------------------------------------------------------------------


@pytest.mark.parametrize("which", PLANS)
def test_pymavlink_uploads_every_waypoints_file(exported, which):
    """Each .waypoints file, loaded by MAVWPLoader, uploads row by row to an ArduPilot vehicle.

    Proves: pymavlink's loader reads every exported WPL file, home row included; a pymavlink
    client's MISSION_ITEM_INT upload is accepted (MISSION_ACK accepted); the vehicle stores
    every row of the file (seq, current, frame, command, autocontinue exact; params and
    altitude to float32; latitude and longitude on the 1e-7 degree grid); a download
    returns the same items; MISSION_CLEAR_ALL empties the vehicle.
    """
    files = exported[which, "wpl"]
    for path in files:
        want = wpl_items(path.read_text(encoding="utf-8"))
        loader = mavwp.MAVWPLoader()
        assert loader.load(str(path)) == len(want)
        items = [item_from_mission_item(loader.wp(seq)) for seq in range(loader.count())]
        with (
            LoopbackVehicle("ardupilot", deadline_s=VEHICLE_DEADLINE_S) as vehicle,
            MissionClient(vehicle.address, timeout_s=TIMEOUT_S) as client,
        ):
            heartbeat = client.connect()
            assert heartbeat.autopilot == mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA
            assert heartbeat.type == mavlink.MAV_TYPE_QUADROTOR
            client.upload(items, MISSION)
            assert vehicle.wait_for_upload(MISSION, 1, TIMEOUT_S)
            stored = vehicle.items(MISSION)
            assert_holds(stored, want, MISSION, f"{path.name}: vehicle")
            assert_identical(stored, items, f"{path.name}: vehicle")
            assert_identical(client.download(MISSION), items, f"{path.name}: download")
            assert client.clear(MISSION) == mavlink.MAV_MISSION_ACCEPTED
            assert vehicle.items(MISSION) == []
            assert vehicle.errors() == []


def test_vehicle_stops_at_its_deadline_and_message_limit():
    """The vehicle thread ends by itself, at its deadline or after max_messages messages.

    A client waiting on a stopped vehicle gets a MissionError after its timeout, not a hang.
    """
    with LoopbackVehicle("px4", deadline_s=0.2) as vehicle:
        assert vehicle.wait_until(lambda: not vehicle.running, TIMEOUT_S)
        assert vehicle.stop_reason == "deadline"
    with (
        LoopbackVehicle("px4", deadline_s=VEHICLE_DEADLINE_S, max_messages=3) as vehicle,
        MissionClient(vehicle.address, timeout_s=0.5) as client,
    ):
        client.connect()  # message 1
        assert client.clear() == mavlink.MAV_MISSION_ACCEPTED  # message 2
        assert client.clear() == mavlink.MAV_MISSION_ACCEPTED  # message 3: the last one
        assert vehicle.wait_until(lambda: not vehicle.running, TIMEOUT_S)
        assert vehicle.stop_reason == "message limit"
        with pytest.raises(MissionError, match="no MISSION_ACK"):
            client.clear()
