"""The typed scenario (layer 3): what the adaptation loop replays.

A scenario is a base instance (GS, radios, profile, altitudes, flight limits, the applications
where they start) and a timeline: each application's track, demand changes, re-tasking events,
relay failures, GS outages (a multi-GS instance's site becoming unavailable) and battery
facts, plus the controller's parameters. The file format and its
reader are :mod:`skyhaul_opt.adaptation.scenario_file` and :mod:`skyhaul_opt.adaptation.read`.

Times are seconds from the scenario's start; positions are metres in the instance's local
frame (the single GS, or the origin of the sites' frame, at the origin).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

from skyhaul_opt.adaptation.params import ControllerParams
from skyhaul_opt.instance.model import Instance


@dataclass(frozen=True)
class Waypoint:
    """An application's position at a time: ``(t_s, x, y)``."""

    t_s: float
    x: float
    y: float


@dataclass(frozen=True)
class Track:
    """Timed waypoints, flown in straight lines between them.

    Before the first waypoint and after the last the application hovers there.
    """

    waypoints: tuple[Waypoint, ...]

    def position(self, t_s: float) -> tuple[float, float]:
        """Where the application is at ``t_s``."""
        points = self.waypoints
        if t_s <= points[0].t_s:
            return points[0].x, points[0].y
        for a, b in itertools.pairwise(points):
            if t_s <= b.t_s:
                share = (t_s - a.t_s) / (b.t_s - a.t_s) if b.t_s > a.t_s else 1.0
                return a.x + share * (b.x - a.x), a.y + share * (b.y - a.y)
        return points[-1].x, points[-1].y

    def top_speed(self) -> float:
        """The fastest leg's speed, m/s (0 for a hovering application)."""
        speeds = [
            math.hypot(b.x - a.x, b.y - a.y) / (b.t_s - a.t_s)
            for a, b in itertools.pairwise(self.waypoints)
            if b.t_s > a.t_s
        ]
        return max(speeds, default=0.0)

    def moving(self, start_s: float, end_s: float) -> bool:
        """Whether the application changes position between ``start_s`` and ``end_s``."""
        return self.position(start_s) != self.position(end_s)


@dataclass(frozen=True)
class DemandChange:
    """From ``t_s`` on, application ``app`` asks for ``demand_mbps``."""

    t_s: float
    app: str
    demand_mbps: float


@dataclass(frozen=True)
class Retask:
    """At ``t_s`` application ``app`` is sent to a new region of interest (trigger (c)).

    Its track from then on is part of the application's track (the file gives both); the
    event itself is what tells the controller to re-plan at once.
    """

    t_s: float
    app: str


@dataclass(frozen=True)
class RelayFailure:
    """At ``t_s`` the relay ``uav`` (its id in the configuration then active) is lost."""

    t_s: float
    uav: str


@dataclass(frozen=True)
class GsOutage:
    """From ``t_s`` on, the GS site ``gs`` is unavailable: its uplink is down for good.

    Its GS UAV (if one is aloft) still stands there and its radios still work, but nothing it
    carries reaches the ground network, and no re-plan may use the site again.
    """

    t_s: float
    gs: str


@dataclass(frozen=True)
class Battery:
    """Battery facts, in minutes of hover (the unit the capacity is given in).

    Attributes
    ----------
    capacity_min
        A full battery: minutes of hover.
    hover_drain_per_min
        Drain per minute aloft (1.0: the capacity's own unit).
    flight_drain_per_m
        Extra drain per metre flown.
    spares
        Charged relays waiting at the depot.
    """

    capacity_min: float
    hover_drain_per_min: float = 1.0
    flight_drain_per_m: float = 0.0
    spares: int = 0


@dataclass(frozen=True)
class Scenario:
    """A base instance and its timeline (see the module docstring)."""

    name: str
    instance: Instance
    duration_s: float
    tracks: dict[str, Track]
    demands: tuple[DemandChange, ...] = ()
    retasks: tuple[Retask, ...] = ()
    failures: tuple[RelayFailure, ...] = ()
    gs_outages: tuple[GsOutage, ...] = ()
    battery: Battery | None = None
    controller: ControllerParams = field(default_factory=ControllerParams)
    description: str = ""
    source: str = field(default="<memory>", compare=False)

    def sites_down(self, t_s: float) -> frozenset[str]:
        """The GS sites unavailable at ``t_s``."""
        return frozenset(o.gs for o in self.gs_outages if o.t_s <= t_s)

    def demand(self, app: str, t_s: float) -> float:
        """Application ``app``'s demand at ``t_s``, Mbps."""
        value = self.instance.application_index[app].demand
        for change in self.demands:
            if change.app == app and change.t_s <= t_s:
                value = change.demand_mbps
        return value
