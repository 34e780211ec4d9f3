"""A minimal MAVLink vehicle and ground client on loopback UDP, for mission-transfer tests.

:class:`LoopbackVehicle` is a MAVLink 2 "autopilot" written with pymavlink's generated
``common`` dialect. It listens on ``127.0.0.1`` on a free port (bound to port 0, reported by
:attr:`LoopbackVehicle.port`), answers whichever peers write to it, sends them HEARTBEATs as
a quadrotor run by PX4 or ArduPilot, and implements the vehicle side of the MAVLink mission
protocol (https://mavlink.io/en/services/mission.html) for the MISSION, FENCE and RALLY
mission types:

* upload: ``MISSION_COUNT`` -> ``MISSION_REQUEST_INT`` for every item -> ``MISSION_ITEM_INT``
  -> ``MISSION_ACK`` (accepted), re-requesting an item that does not arrive in time;
* download: ``MISSION_REQUEST_LIST`` -> ``MISSION_COUNT`` -> ``MISSION_REQUEST_INT`` ->
  ``MISSION_ITEM_INT`` ... -> the client's ``MISSION_ACK``;
* ``MISSION_CLEAR_ALL`` -> ``MISSION_ACK`` (accepted);
* ``MAV_CMD_REQUEST_MESSAGE`` (AUTOPILOT_VERSION) and ``MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES``
  as ``COMMAND_LONG``/``COMMAND_INT``: ``COMMAND_ACK`` accepted, then ``AUTOPILOT_VERSION``;
  any other command: ``COMMAND_ACK`` unsupported, so that no client waits on it.

That is what MAVSDK needs to see a connected autopilot and to run its MissionRaw transfers
(``cpp/src/mavsdk/core/system_impl.cpp`` and ``mavlink_mission_transfer_client.cpp``). The
vehicle stores what it received per mission type. It runs in a background thread that ends at
a deadline or after a number of received messages, whichever comes first, and it is a
context manager that stops the thread and closes the socket on exit.

:class:`MissionClient` is a small ground-station client (pymavlink only) for the same
protocol, for tests that upload without MAVSDK. Every wait of both classes has a timeout.
"""

from __future__ import annotations

import math
import socket
import threading
import time
from collections import Counter
from collections.abc import Callable, Iterable, Sequence
from dataclasses import astuple, dataclass
from typing import Any, ClassVar, Literal, Self

from pymavlink.dialects.v20 import common as mavlink

Address = tuple[str, int]
Firmware = Literal["px4", "ardupilot"]

MISSION = mavlink.MAV_MISSION_TYPE_MISSION
FENCE = mavlink.MAV_MISSION_TYPE_FENCE
RALLY = mavlink.MAV_MISSION_TYPE_RALLY
MISSION_TYPES = (MISSION, FENCE, RALLY)

AUTOPILOTS: dict[str, int] = {
    "px4": mavlink.MAV_AUTOPILOT_PX4,
    "ardupilot": mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA,
}

#: Frames whose x and y are latitude and longitude (degrees * 1e7 in ``MISSION_ITEM_INT``).
GLOBAL_FRAMES = frozenset(
    {
        mavlink.MAV_FRAME_GLOBAL,
        mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
        mavlink.MAV_FRAME_GLOBAL_INT,
        mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT,
        mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT,
    }
)

_CAPABILITIES = (
    mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    | mavlink.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
    | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE
    | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY
    | mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2
)
_RECEIVE_SIZE = 65536


@dataclass(frozen=True)
class MissionItemInt:
    """One ``MISSION_ITEM_INT``: the fields a vehicle stores (targets left out).

    ``x`` and ``y`` are degrees * 1e7 in a global frame and plain integers otherwise; the
    params and ``z`` are float32 values, as on the wire.
    """

    seq: int
    frame: int
    command: int
    current: int
    autocontinue: int
    param1: float
    param2: float
    param3: float
    param4: float
    x: int
    y: int
    z: float
    mission_type: int

    @classmethod
    def from_message(cls, message: Any) -> MissionItemInt:
        """The item of a decoded ``MISSION_ITEM_INT`` message."""
        return cls(
            message.seq,
            message.frame,
            message.command,
            message.current,
            message.autocontinue,
            message.param1,
            message.param2,
            message.param3,
            message.param4,
            message.x,
            message.y,
            message.z,
            message.mission_type,
        )

    @classmethod
    def from_fields(cls, item: Any) -> MissionItemInt:
        """The item of any object with the same attribute names (a MAVSDK ``MissionItem``)."""
        return cls(*(getattr(item, name) for name in cls.__dataclass_fields__))

    def encode(self, mav: mavlink.MAVLink, target: tuple[int, int]) -> Any:
        """The item as a ``MISSION_ITEM_INT`` message for ``target`` (system, component)."""
        return mav.mission_item_int_encode(*target, *astuple(self))


def c_round(value: float) -> int:
    """Round half away from zero, as C's ``round`` (which MAVSDK and pymavlink users use)."""
    return int(math.copysign(math.floor(abs(value) + 0.5), value))


def item_from_mission_item(message: Any) -> MissionItemInt:
    """The ``MISSION_ITEM_INT`` of a float ``MISSION_ITEM`` (what ``MAVWPLoader`` returns).

    Parameters
    ----------
    message
        A pymavlink ``MAVLink_mission_item_message``.

    Returns
    -------
    MissionItemInt
        The same item with x and y as degrees * 1e7 (rounded half away from zero) in a
        global frame, and rounded to integers otherwise.
    """
    scale = 1e7 if message.frame in GLOBAL_FRAMES else 1.0
    return MissionItemInt(
        message.seq,
        message.frame,
        message.command,
        message.current,
        message.autocontinue,
        message.param1,
        message.param2,
        message.param3,
        message.param4,
        c_round(message.x * scale),
        c_round(message.y * scale),
        message.z,
        getattr(message, "mission_type", MISSION),
    )


def _targets_us(message: Any, system_id: int, component_id: int) -> bool:
    """True when the message is broadcast or addressed to this system and component."""
    system = getattr(message, "target_system", 0)
    component = getattr(message, "target_component", 0)
    return system in (0, system_id) and component in (0, component_id)


@dataclass
class _Upload:
    """An upload in progress from one peer."""

    mission_type: int
    count: int
    target: tuple[int, int]
    items: list[MissionItemInt]
    requested_at: float
    retries: int = 0


class LoopbackVehicle:
    """A MAVLink vehicle on loopback UDP that stores the missions it is sent.

    Parameters
    ----------
    autopilot
        ``"px4"`` or ``"ardupilot"``: the HEARTBEAT's ``autopilot`` field, which is what makes
        MAVSDK treat the system as that autopilot.
    system_id, component_id
        The vehicle's MAVLink address.
    host
        Address to bind; ``127.0.0.1`` keeps the vehicle off every other interface.
    deadline_s
        The thread stops this many seconds after :meth:`start`, whatever happens.
    max_messages
        The thread stops after receiving this many MAVLink messages.
    heartbeat_interval_s
        Period of the HEARTBEATs sent to every peer.
    request_timeout_s, request_retries
        During an upload, an item that does not arrive within ``request_timeout_s`` is
        requested again, at most ``request_retries`` times; then the upload is abandoned.

    Examples
    --------
    >>> with LoopbackVehicle("px4", deadline_s=5) as vehicle:  # doctest: +SKIP
    ...     upload_with_some_client(("127.0.0.1", vehicle.port))
    ...     vehicle.items(MISSION)
    """

    def __init__(
        self,
        autopilot: Firmware = "px4",
        *,
        system_id: int = 1,
        component_id: int = mavlink.MAV_COMP_ID_AUTOPILOT1,
        host: str = "127.0.0.1",
        deadline_s: float = 30.0,
        max_messages: int = 20_000,
        heartbeat_interval_s: float = 0.2,
        request_timeout_s: float = 0.3,
        request_retries: int = 5,
    ) -> None:
        if autopilot not in AUTOPILOTS:
            raise ValueError(f"autopilot must be one of {sorted(AUTOPILOTS)}, not {autopilot!r}")
        self.autopilot = autopilot
        self.system_id = system_id
        self.component_id = component_id
        self.deadline_s = deadline_s
        self.max_messages = max_messages
        self.heartbeat_interval_s = heartbeat_interval_s
        self.request_timeout_s = request_timeout_s
        self.request_retries = request_retries
        self._mav = mavlink.MAVLink(None, srcSystem=system_id, srcComponent=component_id)
        self._mav.robust_parsing = True
        self._socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._socket.bind((host, 0))
        self._socket.settimeout(0.02)
        self._lock = threading.Condition()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._finished = False
        self._peers: dict[Address, None] = {}
        self._uploads: dict[Address, _Upload] = {}
        self._stored: dict[int, list[MissionItemInt]] = {kind: [] for kind in MISSION_TYPES}
        self._upload_counts: Counter[int] = Counter()
        self._download_acks: list[tuple[int, int]] = []
        self._received: Counter[str] = Counter()
        self._errors: list[str] = []
        self.stop_reason: str | None = None

    # -- public API --------------------------------------------------------------------

    @property
    def port(self) -> int:
        """The UDP port the vehicle listens on (chosen by the OS)."""
        return int(self._socket.getsockname()[1])

    @property
    def address(self) -> Address:
        """``(host, port)`` of the vehicle."""
        host, port = self._socket.getsockname()[:2]
        return str(host), int(port)

    @property
    def running(self) -> bool:
        """True while the background thread runs."""
        with self._lock:
            return self._thread is not None and not self._finished

    def start(self) -> Self:
        """Start the background thread (once).

        Returns
        -------
        LoopbackVehicle
            This vehicle, so that ``vehicle = LoopbackVehicle().start()`` works.
        """
        if self._thread is not None:
            raise RuntimeError("the vehicle was started already")
        self._thread = threading.Thread(target=self._run, name="loopback-vehicle", daemon=True)
        self._thread.start()
        return self

    def stop(self, timeout_s: float = 2.0) -> None:
        """Stop the thread (waiting at most ``timeout_s`` for it) and close the socket."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout_s)
            if self._thread.is_alive():
                raise RuntimeError("the loopback vehicle thread did not stop")
        self._socket.close()

    def __enter__(self) -> Self:
        return self.start()

    def __exit__(self, *exc_info: object) -> None:
        self.stop()

    def items(self, mission_type: int = MISSION) -> list[MissionItemInt]:
        """The items stored for one mission type (a copy).

        Parameters
        ----------
        mission_type
            ``MAV_MISSION_TYPE_MISSION``, ``_FENCE`` or ``_RALLY``.

        Returns
        -------
        list of MissionItemInt
            The items of the last accepted upload of that type, in order; empty after a clear.
        """
        with self._lock:
            return list(self._stored[mission_type])

    def upload_count(self, mission_type: int = MISSION) -> int:
        """How many uploads of that mission type were accepted."""
        with self._lock:
            return self._upload_counts[mission_type]

    def download_acks(self) -> list[tuple[int, int]]:
        """``(mission_type, MAV_MISSION_RESULT)`` of every ``MISSION_ACK`` a downloader sent."""
        with self._lock:
            return list(self._download_acks)

    def received(self) -> Counter[str]:
        """Received messages by type name (a copy), e.g. ``received()["MISSION_ITEM_INT"]``."""
        with self._lock:
            return Counter(self._received)

    def errors(self) -> list[str]:
        """Protocol problems the vehicle noticed (abandoned uploads, rejected items)."""
        with self._lock:
            return list(self._errors)

    def wait_until(self, condition: Callable[[], bool], timeout_s: float = 3.0) -> bool:
        """Wait until ``condition()`` (called under the vehicle's lock) holds.

        Parameters
        ----------
        condition
            Re-evaluated whenever the vehicle's state changes.
        timeout_s
            Longest wait.

        Returns
        -------
        bool
            Whether the condition held before the timeout.
        """
        with self._lock:
            return self._lock.wait_for(condition, timeout_s)

    def wait_for_upload(self, mission_type: int, count: int, timeout_s: float = 3.0) -> bool:
        """Wait until ``count`` uploads of ``mission_type`` were accepted (``wait_until``)."""
        return self.wait_until(lambda: self._upload_counts[mission_type] >= count, timeout_s)

    # -- the thread --------------------------------------------------------------------

    def _run(self) -> None:
        try:
            self._serve()
        finally:
            with self._lock:
                self._finished = True
                self._lock.notify_all()

    def _serve(self) -> None:
        started = time.monotonic()
        next_heartbeat = started
        messages = 0
        while not self._stop.is_set():
            now = time.monotonic()
            if now - started > self.deadline_s:
                self.stop_reason = "deadline"
                break
            if now >= next_heartbeat:
                self._send_heartbeats()
                next_heartbeat = now + self.heartbeat_interval_s
            self._retry_requests(now)
            try:
                data, peer = self._socket.recvfrom(_RECEIVE_SIZE)
            except (TimeoutError, BlockingIOError):
                continue
            except OSError:
                self.stop_reason = "socket closed"
                break
            for message in self._mav.parse_buffer(data) or []:
                messages += 1
                self._handle(message, peer)
            if messages >= self.max_messages:
                self.stop_reason = "message limit"
                break
        else:
            self.stop_reason = "stopped"

    def _send(self, message: Any, peer: Address) -> None:
        try:
            self._socket.sendto(message.pack(self._mav), peer)
        except OSError as error:  # a peer that went away must not end the vehicle
            self._note(f"send to {peer} failed: {error}")

    def _note(self, problem: str) -> None:
        with self._lock:
            self._errors.append(problem)
            self._lock.notify_all()

    def _send_heartbeats(self) -> None:
        heartbeat = self._mav.heartbeat_encode(
            mavlink.MAV_TYPE_QUADROTOR,
            AUTOPILOTS[self.autopilot],
            mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
            0,
            mavlink.MAV_STATE_STANDBY,
        )
        for peer in list(self._peers):
            self._send(heartbeat, peer)

    def _handle(self, message: Any, peer: Address) -> None:
        kind = message.get_type()
        with self._lock:
            self._received[kind] += 1
        if kind == "BAD_DATA" or message.get_srcSystem() == self.system_id:
            return
        if peer not in self._peers:
            self._peers[peer] = None
            self._send_heartbeats()
        if not _targets_us(message, self.system_id, self.component_id):
            return
        handler = self._handlers.get(kind)
        if handler is not None:
            handler(self, message, peer)

    def _target(self, message: Any) -> tuple[int, int]:
        return message.get_srcSystem(), message.get_srcComponent()

    def _ack(self, message: Any, peer: Address, mission_type: int, result: int) -> None:
        self._send(self._mav.mission_ack_encode(*self._target(message), result, mission_type), peer)

    def _request(self, peer: Address, upload: _Upload) -> None:
        request = self._mav.mission_request_int_encode(
            *upload.target, len(upload.items), upload.mission_type
        )
        self._send(request, peer)
        upload.requested_at = time.monotonic()

    # upload: MISSION_COUNT -> MISSION_REQUEST_INT -> MISSION_ITEM_INT ... -> MISSION_ACK
    def _on_mission_count(self, message: Any, peer: Address) -> None:
        mission_type = message.mission_type
        if mission_type not in MISSION_TYPES:
            self._ack(message, peer, mission_type, mavlink.MAV_MISSION_UNSUPPORTED)
            return
        if message.count == 0:
            self._accept(message, peer, mission_type, [])
            return
        upload = _Upload(mission_type, message.count, self._target(message), [], 0.0)
        self._uploads[peer] = upload
        self._request(peer, upload)

    def _on_mission_item_int(self, message: Any, peer: Address) -> None:
        upload = self._uploads.get(peer)
        if upload is None or message.mission_type != upload.mission_type:
            return
        expected = len(upload.items)
        if message.seq != expected:  # a duplicate or one ahead: ask for the expected one
            self._request(peer, upload)
            return
        upload.items.append(MissionItemInt.from_message(message))
        upload.retries = 0
        if len(upload.items) < upload.count:
            self._request(peer, upload)
            return
        del self._uploads[peer]
        self._accept(message, peer, upload.mission_type, upload.items)

    def _accept(
        self, message: Any, peer: Address, mission_type: int, items: list[MissionItemInt]
    ) -> None:
        with self._lock:
            self._stored[mission_type] = list(items)
            self._upload_counts[mission_type] += 1
            self._lock.notify_all()
        self._ack(message, peer, mission_type, mavlink.MAV_MISSION_ACCEPTED)

    def _retry_requests(self, now: float) -> None:
        for peer, upload in list(self._uploads.items()):
            if now - upload.requested_at < self.request_timeout_s:
                continue
            if upload.retries >= self.request_retries:
                del self._uploads[peer]
                self._note(f"upload from {peer} abandoned at item {len(upload.items)}")
                continue
            upload.retries += 1
            self._request(peer, upload)

    # download: MISSION_REQUEST_LIST -> MISSION_COUNT, MISSION_REQUEST_INT -> MISSION_ITEM_INT
    def _on_mission_request_list(self, message: Any, peer: Address) -> None:
        mission_type = message.mission_type
        if mission_type not in MISSION_TYPES:
            self._ack(message, peer, mission_type, mavlink.MAV_MISSION_UNSUPPORTED)
            return
        count = len(self.items(mission_type))
        self._send(
            self._mav.mission_count_encode(*self._target(message), count, mission_type), peer
        )

    def _on_mission_request_int(self, message: Any, peer: Address) -> None:
        mission_type = message.mission_type
        if mission_type not in MISSION_TYPES:
            self._ack(message, peer, mission_type, mavlink.MAV_MISSION_UNSUPPORTED)
            return
        items = self.items(mission_type)
        if not 0 <= message.seq < len(items):
            self._ack(message, peer, mission_type, mavlink.MAV_MISSION_INVALID_SEQUENCE)
            return
        self._send(items[message.seq].encode(self._mav, self._target(message)), peer)

    def _on_mission_ack(self, message: Any, peer: Address) -> None:
        upload = self._uploads.pop(peer, None)
        if upload is not None:  # the client cancelled its upload
            self._note(f"upload from {peer} ended by the client: {message.type}")
            return
        with self._lock:
            self._download_acks.append((message.mission_type, message.type))
            self._lock.notify_all()

    def _on_mission_clear_all(self, message: Any, peer: Address) -> None:
        mission_type = message.mission_type
        if mission_type == mavlink.MAV_MISSION_TYPE_ALL:
            cleared: Iterable[int] = MISSION_TYPES
        elif mission_type in MISSION_TYPES:
            cleared = (mission_type,)
        else:
            self._ack(message, peer, mission_type, mavlink.MAV_MISSION_UNSUPPORTED)
            return
        with self._lock:
            for kind in cleared:
                self._stored[kind] = []
            self._lock.notify_all()
        self._ack(message, peer, mission_type, mavlink.MAV_MISSION_ACCEPTED)

    # commands
    def _on_command(self, message: Any, peer: Address) -> None:
        wants_version = message.command == mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES or (
            message.command == mavlink.MAV_CMD_REQUEST_MESSAGE
            and int(message.param1) == mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION
        )
        result = mavlink.MAV_RESULT_ACCEPTED if wants_version else mavlink.MAV_RESULT_UNSUPPORTED
        ack = self._mav.command_ack_encode(message.command, result, 0, 0, *self._target(message))
        self._send(ack, peer)
        if wants_version:
            version = self._mav.autopilot_version_encode(
                _CAPABILITIES, 0, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, 0
            )
            self._send(version, peer)

    _handlers: ClassVar[dict[str, Callable[[LoopbackVehicle, Any, Address], None]]] = {
        "MISSION_COUNT": _on_mission_count,
        "MISSION_ITEM_INT": _on_mission_item_int,
        "MISSION_REQUEST_LIST": _on_mission_request_list,
        "MISSION_REQUEST_INT": _on_mission_request_int,
        "MISSION_ACK": _on_mission_ack,
        "MISSION_CLEAR_ALL": _on_mission_clear_all,
        "COMMAND_LONG": _on_command,
        "COMMAND_INT": _on_command,
    }


class MissionError(RuntimeError):
    """A mission transfer that timed out or that the vehicle refused."""


class MissionClient:
    """A small ground-station client of the mission protocol, with pymavlink only.

    Parameters
    ----------
    vehicle
        ``(host, port)`` of the vehicle.
    system_id, component_id
        The client's own address (255/190 is what ground stations use).
    timeout_s
        Longest wait for any single reply; a whole transfer also has a deadline of
        ``timeout_s`` times its number of items plus two.
    """

    def __init__(
        self,
        vehicle: Address,
        *,
        system_id: int = 255,
        component_id: int = mavlink.MAV_COMP_ID_MISSIONPLANNER,
        timeout_s: float = 3.0,
    ) -> None:
        self.vehicle = vehicle
        self.timeout_s = timeout_s
        self._mav = mavlink.MAVLink(None, srcSystem=system_id, srcComponent=component_id)
        self._mav.robust_parsing = True
        self._socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._socket.bind(("127.0.0.1", 0))
        self._pending: list[Any] = []
        self.target: tuple[int, int] = (1, mavlink.MAV_COMP_ID_AUTOPILOT1)

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def close(self) -> None:
        """Close the socket."""
        self._socket.close()

    def send(self, message: Any) -> None:
        """Send one pymavlink message to the vehicle."""
        self._socket.sendto(message.pack(self._mav), self.vehicle)

    def receive(self, types: Sequence[str], timeout_s: float | None = None) -> Any:
        """The next message of one of ``types`` from the vehicle.

        Parameters
        ----------
        types
            Message type names, e.g. ``["MISSION_REQUEST_INT", "MISSION_ACK"]``.
        timeout_s
            Longest wait (default: the client's ``timeout_s``).

        Returns
        -------
        pymavlink message

        Raises
        ------
        MissionError
            When no such message arrives in time.
        """
        deadline = time.monotonic() + (self.timeout_s if timeout_s is None else timeout_s)
        while True:
            while self._pending:
                message = self._pending.pop(0)
                if message.get_type() in types:
                    return message
            left = deadline - time.monotonic()
            if left <= 0:
                raise MissionError(f"no {'/'.join(types)} within the timeout")
            self._socket.settimeout(left)
            try:
                data = self._socket.recv(_RECEIVE_SIZE)
            except TimeoutError:
                continue
            self._pending.extend(self._mav.parse_buffer(data) or [])

    def connect(self) -> Any:
        """Say hello with a HEARTBEAT and wait for the vehicle's; it becomes the target.

        Returns
        -------
        pymavlink message
            The vehicle's HEARTBEAT.
        """
        self.send(
            self._mav.heartbeat_encode(
                mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, mavlink.MAV_STATE_ACTIVE
            )
        )
        heartbeat = self.receive(["HEARTBEAT"])
        self.target = (heartbeat.get_srcSystem(), heartbeat.get_srcComponent())
        return heartbeat

    def upload(self, items: Sequence[MissionItemInt], mission_type: int = MISSION) -> None:
        """Upload items: ``MISSION_COUNT``, then one ``MISSION_ITEM_INT`` per request.

        Parameters
        ----------
        items
            Items with ``seq`` 0, 1, ... and ``mission_type`` equal to ``mission_type``.
        mission_type
            The mission type of the transfer.

        Raises
        ------
        MissionError
            On a timeout or when the final ``MISSION_ACK`` is not ``MAV_MISSION_ACCEPTED``.
        """
        deadline = time.monotonic() + self.timeout_s * (len(items) + 2)
        self.send(self._mav.mission_count_encode(*self.target, len(items), mission_type))
        while time.monotonic() < deadline:
            reply = self.receive(["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"])
            if reply.get_type() == "MISSION_ACK":
                if reply.type != mavlink.MAV_MISSION_ACCEPTED:
                    raise MissionError(f"the vehicle refused the upload: MISSION_ACK {reply.type}")
                return
            if reply.mission_type != mission_type or not 0 <= reply.seq < len(items):
                raise MissionError(f"unexpected request {reply}")
            self.send(items[reply.seq].encode(self._mav, self.target))
        raise MissionError("the upload did not finish before its deadline")

    def download(self, mission_type: int = MISSION) -> list[MissionItemInt]:
        """Download the items of one mission type, and acknowledge them.

        Raises
        ------
        MissionError
            On a timeout or an unexpected reply.
        """
        self.send(self._mav.mission_request_list_encode(*self.target, mission_type))
        count = self.receive(["MISSION_COUNT"]).count
        items: list[MissionItemInt] = []
        for seq in range(count):
            self.send(self._mav.mission_request_int_encode(*self.target, seq, mission_type))
            reply = self.receive(["MISSION_ITEM_INT"])
            if reply.seq != seq or reply.mission_type != mission_type:
                raise MissionError(f"asked for item {seq}, got {reply}")
            items.append(MissionItemInt.from_message(reply))
        self.send(
            self._mav.mission_ack_encode(*self.target, mavlink.MAV_MISSION_ACCEPTED, mission_type)
        )
        return items

    def clear(self, mission_type: int = mavlink.MAV_MISSION_TYPE_ALL) -> int:
        """Send ``MISSION_CLEAR_ALL`` and return the ``MISSION_ACK`` result."""
        self.send(self._mav.mission_clear_all_encode(*self.target, mission_type))
        return int(self.receive(["MISSION_ACK"]).type)
