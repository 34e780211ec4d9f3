"""Configurations (what a solver decides) and solutions (a configuration with its record).

A configuration fixes the position and yaw of every UAV and how every session is routed.
Non-splittable routing gives each session one path; a splittable solution gives it several
paths with the fraction of its traffic on each. Paths list node ids in the direction the
traffic flows: from the application to ``"GS"`` upstream, from ``"GS"`` to the application
downstream.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from skyhaul_opt.geometry import on_degree_grid
from skyhaul_opt.instance.model import GS_ID


@dataclass(frozen=True)
class NodePose:
    """Where a UAV is and how it is yawed: metres east/north of the GS, yaw in radians.

    The yaw is kept on the degree grid (:func:`~skyhaul_opt.geometry.on_degree_grid`), so a
    configuration survives a write and a read bit for bit.
    """

    id: str
    x: float
    y: float
    yaw: float = 0.0

    def __post_init__(self) -> None:
        # Snap the yaw (by an ulp at most) to a value that files in degrees represent exactly.
        object.__setattr__(self, "yaw", on_degree_grid(float(self.yaw)))
        object.__setattr__(self, "x", float(self.x))
        object.__setattr__(self, "y", float(self.y))

    @property
    def position(self) -> np.ndarray:
        """``(x, y)`` in metres."""
        return np.array([self.x, self.y])


@dataclass(frozen=True)
class PathShare:
    """One path of a session and the fraction of the session's traffic it carries."""

    path: tuple[str, ...]
    fraction: float = 1.0


@dataclass(frozen=True, eq=True)
class Configuration:
    """Positions, yaws and routes: the output of every solver.

    Parameters
    ----------
    ground_station
        The GS UAV: id ``"GS"`` at the origin on a single-GS instance; on a multi-GS
        instance, the first GS the configuration uses.
    relays
        The deployed relay UAVs.
    applications
        The application UAVs, with the yaws the configuration gives them.
    routes
        For every session id, its paths; a non-splittable route is one path with fraction 1.
    other_ground_stations
        The further GS UAVs used on a multi-GS instance (one per chosen site).
    """

    ground_station: NodePose
    relays: tuple[NodePose, ...]
    applications: tuple[NodePose, ...]
    routes: Mapping[str, tuple[PathShare, ...]] = field(default_factory=dict)
    other_ground_stations: tuple[NodePose, ...] = ()

    __hash__ = None  # type: ignore[assignment]  # routes is a mapping

    @classmethod
    def with_paths(
        cls,
        ground_station: NodePose,
        relays: tuple[NodePose, ...] | list[NodePose],
        applications: tuple[NodePose, ...] | list[NodePose],
        paths: Mapping[str, tuple[str, ...] | list[str]],
    ) -> Configuration:
        """Build a non-splittable configuration from one path per session."""
        routes = {sid: (PathShare(tuple(path), 1.0),) for sid, path in paths.items()}
        return cls(ground_station, tuple(relays), tuple(applications), routes)

    @property
    def ground_stations(self) -> tuple[NodePose, ...]:
        """Every GS UAV the configuration uses."""
        return (self.ground_station, *self.other_ground_stations)

    @cached_property
    def nodes(self) -> dict[str, NodePose]:
        """Every UAV by id (GSs, relays, applications)."""
        found = {self.ground_station.id: self.ground_station}
        for node in (*self.other_ground_stations, *self.relays, *self.applications):
            found.setdefault(node.id, node)
        return found

    @property
    def relay_count(self) -> int:
        """Number of deployed relays."""
        return len(self.relays)

    @property
    def splittable(self) -> bool:
        """Whether some session is split over several paths."""
        return any(len(shares) != 1 or shares[0].fraction != 1.0 for shares in self.routes.values())

    def path(self, session_id: str) -> tuple[str, ...]:
        """The single path of a non-splittable session."""
        shares = self.routes[session_id]
        if len(shares) != 1:
            raise ValueError(f"session {session_id} is split over {len(shares)} paths")
        return shares[0].path

    def used_relays(self) -> set[str]:
        """Ids of relays that some path goes through."""
        relay_ids = {r.id for r in self.relays}
        return {
            node
            for shares in self.routes.values()
            for share in shares
            for node in share.path
            if node in relay_ids
        }


def default_ground_station(yaw: float = 0.0) -> NodePose:
    """The GS UAV at the origin."""
    return NodePose(GS_ID, 0.0, 0.0, yaw)


@dataclass
class Solution:
    """A configuration with the record of how it was obtained and what it achieves.

    Parameters
    ----------
    instance
        Name of the instance solved.
    configuration
        The configuration.
    method
        The ``--method`` that produced it.
    target_lambda
        The satisfaction the configuration must reach to be feasible.
    parameters
        The method's parameters.
    metrics
        What the verifier measured (relays, lambda, throughputs, ...).
    statistics
        Solver statistics (times, model sizes, status, bound, gap, ...).
    """

    instance: str
    configuration: Configuration
    method: str = "manual"
    target_lambda: float = 1.0
    parameters: dict[str, Any] = field(default_factory=dict)
    metrics: dict[str, Any] = field(default_factory=dict)
    statistics: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.target_lambda) and 0.0 <= self.target_lambda <= 1.0):
            raise ValueError(f"target_lambda must lie in [0, 1], got {self.target_lambda}")


@dataclass
class SolverOutput:
    """What a solver hands back before verification.

    Parameters
    ----------
    configuration
        The configuration found.
    parameters
        The parameters the solver ran with (recorded in the solution file).
    statistics
        Solver statistics: status, times, model sizes, bounds, ...
    """

    configuration: Configuration
    parameters: dict[str, Any] = field(default_factory=dict)
    statistics: dict[str, Any] = field(default_factory=dict)
