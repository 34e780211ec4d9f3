"""A working configuration whose sessions are split over several GSs, for joint contraction.

:class:`~skyhaul_opt.heuristics.working.Working` keeps one path per session and one GS at the
origin. Here every share of a split session (``"<session>@<k>"``, carrying its fraction of the
demand) is a path of its own, so the angular step (:mod:`skyhaul_opt.heuristics.contraction`)
contracts relays across sessions and GSs alike; the GS nodes are the sites in use, with their
own radios; and an application whose shares leave over several first hops (all on its one
radio) is aimed by Solve_Orient rather than at one neighbour. :meth:`configuration` merges the
shares back into the sessions' routes, so the contraction verifies every step on the real
instance.
"""

from __future__ import annotations

import math

import numpy as np

from skyhaul_opt.configuration.model import Configuration, NodePose, PathShare
from skyhaul_opt.geometry import serving_radio
from skyhaul_opt.heuristics.solve_orient import solve_orient
from skyhaul_opt.heuristics.working import Working
from skyhaul_opt.instance.model import APP_RADIOS, Instance, RadioLayout

SHARE_MARK = "@"


class SplitWorking(Working):
    """Shares of split sessions as paths of their own, on several GSs."""

    def __init__(self, instance: Instance, configuration: Configuration) -> None:
        single = Configuration(
            configuration.ground_station,
            configuration.relays,
            configuration.applications,
            {},
            configuration.other_ground_stations,
        )
        super().__init__(instance, single)
        self.stations = [g.id for g in configuration.ground_stations]
        self.session_of: dict[str, str] = {}
        self.fraction: dict[str, float] = {}
        demand = dict(self.demand)
        app_of = dict(self.app_of)
        self.demand, self.app_of = {}, {}
        for session in instance.sessions:
            for k, share in enumerate(configuration.routes[session.id]):
                key = f"{session.id}{SHARE_MARK}{k}"
                self.routes[key] = list(share.path)
                self.session_of[key] = session.id
                self.fraction[key] = share.fraction
                self.demand[key] = demand[session.id] * share.fraction
                self.app_of[key] = app_of[session.id]

    def layout(self, node: str) -> RadioLayout:
        """The radio layout of a node (a GS node has its site's radios)."""
        if node in self.stations:
            return self.instance.site_index[node].radios
        return super().layout(node)

    def _fans_out(self, node: str) -> bool:
        return node in self.instance.application_index and len(self.neighbours(node)) > 1

    def aim_applications(self) -> None:
        """Aim each application at its neighbour, or by Solve_Orient when it has several."""
        super().aim_applications()
        for app in self.instance.applications:
            if not self._fans_out(app.id):
                continue
            around = self.neighbours(app.id)
            names = sorted(around)
            self.yaw[app.id] = solve_orient(
                self.position[app.id],
                APP_RADIOS,
                np.array([self.position[n] for n in names]),
                self.far_angles(app.id, names),
                np.array([around[n] for n in names]),
                self.instance.profile,
            ).yaw

    def end_angle(self, node: str, toward: str) -> float:
        """Off-boresight angle at ``node``'s end; from its yaw at an application that fans out."""
        if not self._fans_out(node):
            return super().end_angle(node, toward)
        delta = self.position[toward] - self.position[node]
        _, alpha = serving_radio(
            math.atan2(delta[1], delta[0]), self.yaw[node], APP_RADIOS.offsets_array
        )
        return float(alpha)

    def configuration(self) -> Configuration:
        """The configuration: shares merged into routes (equal paths summed), relays renumbered."""
        rename, relays, apps = self._renumbered(self.routes.values())
        shares: dict[str, dict[tuple[str, ...], float]] = {}
        for key, path in self.routes.items():
            renamed = tuple(rename.get(n, n) for n in path)
            paths = shares.setdefault(self.session_of[key], {})
            paths[renamed] = paths.get(renamed, 0.0) + self.fraction[key]
        routes = {
            s.id: tuple(PathShare(p, f) for p, f in shares[s.id].items())
            for s in self.instance.sessions
        }
        used = {
            path[-1] if s.direction == "upstream" else path[0]
            for s in self.instance.sessions
            for path in shares[s.id]
        }
        stations = [
            NodePose(g, float(self.position[g][0]), float(self.position[g][1]), self.yaw[g])
            for g in self.stations
            if g in used or self.instance.site_index[g].fixed
        ]
        return Configuration(stations[0], relays, apps, routes, tuple(stations[1:]))
