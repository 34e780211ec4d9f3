"""A mutable configuration for heuristics that edit one relay at a time.

It keeps positions, yaws and one path per session, answers who neighbours whom and with what
load, re-aims applications and re-runs Solve_Orient at single nodes, and converts to and from
:class:`~skyhaul_opt.configuration.model.Configuration`.
"""

from __future__ import annotations

import copy
import itertools
import math
from collections.abc import Iterable

import numpy as np

from skyhaul_opt.configuration.model import Configuration, NodePose, PathShare
from skyhaul_opt.geometry import serving_radio
from skyhaul_opt.heuristics.solve_orient import Orientation, solve_orient
from skyhaul_opt.instance.model import APP_RADIOS, GS_ID, Instance, RadioLayout
from skyhaul_opt.instance.naming import relay_namer


class Working:
    """Positions, yaws and routes under construction."""

    def __init__(self, instance: Instance, configuration: Configuration) -> None:
        self.instance = instance
        self.position = {
            n.id: np.array([n.x, n.y], dtype=float) for n in configuration.nodes.values()
        }
        self.yaw = {n.id: n.yaw for n in configuration.nodes.values()}
        self.relays = [r.id for r in configuration.relays]
        self.routes = {sid: list(configuration.path(sid)) for sid in configuration.routes}
        self.demand = {s.id: s.demand for s in instance.sessions}
        self.app_of = {s.id: s.app for s in instance.sessions}
        self._counter = len(self.relays)
        self._name = relay_namer(instance)
        self._adjacency: dict[str, dict[str, float]] | None = None
        self._through: dict[str, frozenset[str]] | None = None

    def copy(self) -> Working:
        """An independent copy (the instance is shared, not copied)."""
        other = copy.copy(self)
        other.position = {n: p.copy() for n, p in self.position.items()}
        other.yaw = dict(self.yaw)
        other.relays = list(self.relays)
        other.routes = {sid: list(path) for sid, path in self.routes.items()}
        return other

    def _index(self) -> None:
        """Neighbours with loads, and sessions per node, computed once per set of routes."""
        adjacency: dict[str, dict[str, float]] = {}
        through: dict[str, set[str]] = {}
        for sid, path in self.routes.items():
            for node in path:
                through.setdefault(node, set()).add(sid)
            for u, v in itertools.pairwise(path):
                for a, b in ((u, v), (v, u)):
                    row = adjacency.setdefault(a, {})
                    row[b] = row.get(b, 0.0) + self.demand[sid]
        self._adjacency = adjacency
        self._through = {n: frozenset(s) for n, s in through.items()}

    # --- structure -------------------------------------------------------------------
    def layout(self, node: str) -> RadioLayout:
        """The radio layout of a node."""
        if node == GS_ID:
            return self.instance.ground_station
        if node in self.instance.application_index:
            return APP_RADIOS
        return self.instance.relay_radios

    def loads(self) -> dict[frozenset[str], float]:
        """Load of every undirected link."""
        found: dict[frozenset[str], float] = {}
        for sid, path in self.routes.items():
            for u, v in itertools.pairwise(path):
                key = frozenset((u, v))
                found[key] = found.get(key, 0.0) + self.demand[sid]
        return found

    def neighbours(self, node: str) -> dict[str, float]:
        """Neighbours of a node and the load on the link to each."""
        if self._adjacency is None:
            self._index()
        assert self._adjacency is not None  # _index sets it
        return dict(self._adjacency.get(node, {}))

    def sessions_through(self, node: str) -> frozenset[str]:
        """Sessions whose path visits a node."""
        if self._through is None:
            self._index()
        assert self._through is not None  # _index sets it
        return self._through.get(node, frozenset())

    def new_relay_id(self) -> str:
        """A relay id not used yet."""
        while True:
            self._counter += 1
            rid = self._name(self._counter)
            if rid not in self.position:
                return rid

    # --- edits -----------------------------------------------------------------------
    def add_relay(self, point: np.ndarray, yaw: float = 0.0) -> str:
        """A new relay at ``point`` (on no route yet); returns its id."""
        rid = self.new_relay_id()
        self.position[rid] = np.asarray(point, dtype=float)
        self.yaw[rid] = yaw
        self.relays.append(rid)
        return rid

    def set_routes(self, routes: dict[str, list[str]]) -> None:
        """Give the listed sessions new paths; relays no route uses any more are dropped."""
        self.routes.update({sid: list(path) for sid, path in routes.items()})
        self._adjacency = self._through = None
        used = {n for path in self.routes.values() for n in path}
        for node in list(self.relays):
            if node not in used:
                self.relays.remove(node)
                del self.position[node], self.yaw[node]

    def replace(self, old: set[str], new: str) -> None:
        """Route every session through ``new`` instead of any node of ``old``; cut loops."""
        routes = {}
        for sid, path in self.routes.items():
            path = [new if n in old else n for n in path]
            simple: list[str] = []
            for node in path:
                if node in simple:
                    simple = simple[: simple.index(node) + 1]
                else:
                    simple.append(node)
            routes[sid] = simple
        self.set_routes(routes)

    def aim_applications(self) -> None:
        """Every application aims at its neighbour."""
        for app in self.instance.applications:
            around = sorted(self.neighbours(app.id))
            if around:
                delta = self.position[around[0]] - self.position[app.id]
                self.yaw[app.id] = math.atan2(delta[1], delta[0])

    def end_angle(self, node: str, toward: str) -> float:
        """Off-boresight angle (radians) at ``node``'s end of its link to ``toward``.

        From ``node``'s stored yaw by the serving-radio rule; 0 for an unlimited layout (a
        radio aimed exactly) and for an application (re-aimed at its neighbour).
        """
        layout = self.layout(node)
        if layout.unlimited or node in self.instance.application_index:
            return 0.0
        delta = self.position[toward] - self.position[node]
        _, alpha = serving_radio(
            math.atan2(delta[1], delta[0]), self.yaw[node], layout.offsets_array
        )
        return float(alpha)

    def far_angles(self, node: str, around: list[str], optimistic: bool = False) -> np.ndarray:
        """Off-boresight angle at each neighbour's end of its link to ``node``."""
        if optimistic:
            return np.zeros(len(around))
        return np.array([self.end_angle(other, node) for other in around])

    def raw_capacity(self, u: str, v: str) -> float:
        """The capacity model's raw value (before threshold and cap) of the link ``u``-``v``.

        Both ends' angles are :meth:`end_angle`'s, so the link is priced as the verifier does.
        """
        delta = self.position[v] - self.position[u]
        angles = (math.degrees(self.end_angle(u, v)), math.degrees(self.end_angle(v, u)))
        dist = math.hypot(delta[0], delta[1])
        return float(self.instance.profile.raw(dist, *angles))

    def orient(self, node: str, optimistic: bool = False) -> Orientation | None:
        """Solve_Orient at one relay or the GS (its new yaw is stored); None for others."""
        layout = self.layout(node)
        if node in self.instance.application_index or layout.unlimited:
            return None
        around = self.neighbours(node)
        names = sorted(around)
        result = solve_orient(
            self.position[node],
            layout,
            np.array([self.position[n] for n in names]),
            self.far_angles(node, names, optimistic),
            np.array([around[n] for n in names]),
            self.instance.profile,
        )
        self.yaw[node] = result.yaw
        return result

    # --- conversion ------------------------------------------------------------------
    def _renumbered(
        self, paths: Iterable[list[str]]
    ) -> tuple[dict[str, str], tuple[NodePose, ...], tuple[NodePose, ...]]:
        """The renaming of relays from 1 in order of first use on ``paths``, and the poses."""
        order: list[str] = []
        for path in paths:
            for node in path:
                if node in self.relays and node not in order:
                    order.append(node)
        rename = {old: self._name(k) for k, old in enumerate(order, start=1)}
        relays = tuple(
            NodePose(rename[r], float(self.position[r][0]), float(self.position[r][1]), self.yaw[r])
            for r in order
        )
        apps = tuple(NodePose(a.id, a.x, a.y, self.yaw[a.id]) for a in self.instance.applications)
        return rename, relays, apps

    def configuration(self) -> Configuration:
        """The configuration (relays renumbered from 1 in order of first use on the routes)."""
        rename, relays, apps = self._renumbered(self.routes[s.id] for s in self.instance.sessions)
        routes = {
            sid: (PathShare(tuple(rename.get(n, n) for n in path), 1.0),)
            for sid, path in self.routes.items()
        }
        return Configuration(NodePose(GS_ID, 0.0, 0.0, self.yaw[GS_ID]), relays, apps, routes)
