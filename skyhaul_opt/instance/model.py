"""The typed instance (layer 3): validated, immutable data that solvers work on.

Angles are radians here, positions metres east/north of the origin. A single-GS instance has
its ground-station (GS) UAV, node ``"GS"``, at the origin; a multi-GS instance lists its GS
sites (:class:`GroundStationSite`), each fixed (always used) or a candidate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

import numpy as np

from skyhaul_opt.capacity.profile import RadioProfile
from skyhaul_opt.geometry import TWO_PI, symmetry_period

GS_ID = "GS"
Direction = Literal["upstream", "downstream"]


@dataclass(frozen=True)
class RadioLayout:
    """The horizontal radios of one UAV type.

    Parameters
    ----------
    offsets
        Mounting offsets in radians, one per radio; ``None`` means unlimited radios (every
        link gets its own, perfectly aimed radio, as the paper assumes for the GS).
    """

    offsets: tuple[float, ...] | None

    @classmethod
    def equally_spaced(cls, count: int) -> RadioLayout:
        """``count`` radios at ``2 pi m / count``."""
        return cls(tuple(TWO_PI * m / count for m in range(count)))

    @property
    def unlimited(self) -> bool:
        """Whether every link gets its own aligned radio."""
        return self.offsets is None

    @property
    def count(self) -> int | None:
        """Number of radios, ``None`` when unlimited."""
        return None if self.offsets is None else len(self.offsets)

    @cached_property
    def offsets_array(self) -> np.ndarray:
        """Offsets as an array (empty when unlimited)."""
        return np.asarray(self.offsets if self.offsets is not None else (), dtype=float)

    @cached_property
    def period(self) -> float:
        """Yaw period of the layout: searches over yaw run over ``[0, period)``."""
        if self.offsets is None:
            return TWO_PI
        return symmetry_period(self.offsets_array)


APP_RADIOS = RadioLayout((0.0,))


@dataclass(frozen=True)
class Application:
    """An application UAV at a fixed position."""

    id: str
    x: float
    y: float
    demand: float
    directions: tuple[Direction, ...] = ("upstream",)

    @property
    def position(self) -> np.ndarray:
        """``(x, y)`` in metres."""
        return np.array([self.x, self.y])

    @property
    def radius(self) -> float:
        """Distance from the GS in metres."""
        return math.hypot(self.x, self.y)

    @property
    def theta(self) -> float:
        """Bearing from the GS in radians."""
        return math.atan2(self.y, self.x)


@dataclass(frozen=True)
class Session:
    """One traffic session between an application UAV and the GS.

    Its id is the application's id, or ``"<app>:up"`` / ``"<app>:down"`` when the application
    has sessions in both directions.
    """

    id: str
    app: str
    direction: Direction
    demand: float

    @property
    def source(self) -> str:
        """Node where the session's traffic enters the network."""
        return self.app if self.direction == "upstream" else GS_ID

    @property
    def sink(self) -> str:
        """Node where the session's traffic leaves the network."""
        return GS_ID if self.direction == "upstream" else self.app


@dataclass(frozen=True)
class GroundStationSite:
    """A place where the backhaul reaches the ground network: one GS UAV, if it is used.

    Attributes
    ----------
    id
        The GS node's id in configurations and routes.
    x, y
        Position, metres east and north of the origin.
    radios
        Its horizontal radios.
    uplink
        Capacity of its connection to the ground network (Mbps); ``None`` for unlimited.
    fixed
        Always used; otherwise a candidate that a method may choose.
    """

    id: str
    x: float
    y: float
    radios: RadioLayout
    uplink: float | None = None
    fixed: bool = False

    @property
    def position(self) -> np.ndarray:
        """``(x, y)`` in metres."""
        return np.array([self.x, self.y])


@dataclass(frozen=True)
class AltitudeBand:
    """Altitudes (m above the GS take-off point) for operation and migration layers.

    ``error`` is how far a vehicle may be above or below the altitude it was told to hold
    (``altitude.error_m``); layers are at least the safety distance plus twice it apart, and the
    separation checker counts every vertical distance ``2 * error`` short. The default spacing
    (14 m) is that least one for the default safety distance (10 m) and error (2 m).
    """

    operating: float = 60.0
    layer_spacing: float = 14.0
    floor: float = 20.0
    ceiling: float = 120.0
    error: float = 2.0


@dataclass(frozen=True)
class FlightParameters:
    """Speeds (m/s) and the minimum separation between UAVs (m)."""

    horizontal_speed: float = 5.0
    climb_rate: float = 2.0
    safety_distance: float = 10.0


@dataclass(frozen=True)
class GeodeticOrigin:
    """WGS84 position of the GS take-off point."""

    lat: float
    lon: float
    amsl: float = 0.0


@dataclass(frozen=True)
class Instance:
    """A validated DCR instance.

    Build one with :func:`skyhaul_opt.instance.read_instance` (from a file) or
    :func:`skyhaul_opt.instance.instance_from_document` (from a dict); both run every check.
    """

    name: str
    profile: RadioProfile
    ground_station: RadioLayout
    relay_radios: RadioLayout
    applications: tuple[Application, ...]
    max_relays: int | None = None
    altitude: AltitudeBand = field(default_factory=AltitudeBand)
    flight: FlightParameters = field(default_factory=FlightParameters)
    origin: GeodeticOrigin | None = None
    description: str = ""
    source: str = field(default="<memory>", compare=False)
    ground_stations: tuple[GroundStationSite, ...] = ()

    @cached_property
    def sites(self) -> tuple[GroundStationSite, ...]:
        """The GS sites: those listed, or the one fixed GS at the origin (``ground_station``)."""
        if self.ground_stations:
            return self.ground_stations
        return (GroundStationSite(GS_ID, 0.0, 0.0, self.ground_station, fixed=True),)

    @property
    def multi_gs(self) -> bool:
        """Whether the instance lists its GS sites (more than the one GS at the origin)."""
        return bool(self.ground_stations)

    @cached_property
    def site_index(self) -> dict[str, GroundStationSite]:
        """GS sites by id."""
        return {site.id: site for site in self.sites}

    def gs_distance(self, app_id: str) -> float:
        """Distance (m) from an application to its nearest GS site (the origin's GS, alone)."""
        app = self.application_index[app_id]
        if not self.ground_stations:
            return app.radius
        return min(math.hypot(app.x - s.x, app.y - s.y) for s in self.ground_stations)

    @cached_property
    def sessions(self) -> tuple[Session, ...]:
        """All sessions, in application order (upstream before downstream)."""
        found = []
        for app in self.applications:
            both = len(app.directions) > 1
            for direction in app.directions:
                suffix = (":up" if direction == "upstream" else ":down") if both else ""
                found.append(Session(app.id + suffix, app.id, direction, app.demand))
        return tuple(found)

    @cached_property
    def application_index(self) -> dict[str, Application]:
        """Applications by id."""
        return {app.id: app for app in self.applications}

    @cached_property
    def app_positions(self) -> np.ndarray:
        """Application positions, shape ``(K, 2)``."""
        return np.array([[a.x, a.y] for a in self.applications], dtype=float)

    def app_load(self, app_id: str) -> float:
        """Total demand of an application's sessions (they share its single radio)."""
        return sum(s.demand for s in self.sessions if s.app == app_id)
