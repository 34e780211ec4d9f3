"""Yaws for a whole configuration whose positions and routes are fixed.

Applications aim at their neighbour. Every relay and the GS then get their yaw from
Solve_Orient in rounds (GS first, then relays nearest the GS first): a first, optimistic round
as if every neighbour were aimed back, then rounds with the neighbours' actual yaws, until no
yaw changes by more than a tolerance or the round limit is reached.
Each step can only raise the node's own worst-sector ``lambda``; a neighbour's may fall, so
the rounds are a local search, and the verifier judges the result.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from skyhaul_opt.configuration.model import Configuration, NodePose, PathShare
from skyhaul_opt.geometry import serving_radio
from skyhaul_opt.heuristics.solve_orient import solve_orient
from skyhaul_opt.instance.model import APP_RADIOS, GS_ID, Instance, RadioLayout

ROUNDS = 4
YAW_TOL = 1e-9


def link_loads(instance: Instance, routes) -> dict[frozenset[str], float]:
    """Load (Mbps) of every undirected link of the routes."""
    demand = {s.id: s.demand for s in instance.sessions}
    loads: dict[frozenset[str], float] = {}
    for sid, shares in routes.items():
        for share in shares:
            for u, v in zip(share.path, share.path[1:], strict=False):
                key = frozenset((u, v))
                loads[key] = loads.get(key, 0.0) + demand[sid] * share.fraction
    return loads


def orient_configuration(
    instance: Instance,
    relays: list[tuple[str, float, float]] | list[NodePose],
    routes: Mapping[str, tuple[PathShare, ...]],
    rounds: int = ROUNDS,
) -> Configuration:
    """A configuration with Solve_Orient yaws for given relay positions and routes.

    Parameters
    ----------
    instance
        The instance (application positions, radio layouts, profile).
    relays
        Relay ids and positions (poses' yaws are the starting yaws).
    routes
        Paths (and fractions) per session.
    rounds
        Upper bound on the Solve_Orient rounds.

    Returns
    -------
    Configuration
        GS, relays and applications with yaws.
    """
    positions = {GS_ID: np.zeros(2)}
    yaw = {GS_ID: 0.0}
    for app in instance.applications:
        positions[app.id] = np.array([app.x, app.y])
    for relay in relays:
        rid, x, y = (relay.id, relay.x, relay.y) if isinstance(relay, NodePose) else relay
        positions[rid] = np.array([x, y], dtype=float)
        yaw[rid] = relay.yaw if isinstance(relay, NodePose) else 0.0
    loads = link_loads(instance, routes)
    neighbours: dict[str, list[str]] = {}
    for key in loads:
        u, v = tuple(key)
        neighbours.setdefault(u, []).append(v)
        neighbours.setdefault(v, []).append(u)
    for node in neighbours:
        neighbours[node].sort()
    for app in instance.applications:
        first = neighbours.get(app.id, [GS_ID])[0]
        delta = positions[first] - positions[app.id]
        yaw[app.id] = math.atan2(delta[1], delta[0])

    def layout(node: str) -> RadioLayout:
        if node == GS_ID:
            return instance.ground_station
        if node in instance.application_index:
            return APP_RADIOS
        return instance.relay_radios

    relay_ids = [n for n in positions if n not in instance.application_index and n != GS_ID]
    order = [GS_ID, *sorted(relay_ids, key=lambda n: (float(np.hypot(*positions[n])), n))]
    for round_number in range(rounds + 1):
        changed = False
        for node in order:
            around = neighbours.get(node, [])
            if not around or layout(node).unlimited:
                continue
            far = []
            for other in around:
                if round_number == 0:  # optimistic start: neighbours will aim at us
                    far.append(0.0)
                    continue
                delta = positions[node] - positions[other]
                bearing = math.atan2(delta[1], delta[0])
                other_layout = layout(other)
                if other_layout.unlimited:
                    far.append(0.0)
                else:
                    _, alpha = serving_radio(bearing, yaw[other], other_layout.offsets_array)
                    far.append(float(alpha))
            result = solve_orient(
                positions[node],
                layout(node),
                np.array([positions[o] for o in around]),
                np.array(far),
                np.array([loads[frozenset((node, o))] for o in around]),
                instance.profile,
            )
            if abs(math.remainder(result.yaw - yaw[node], 2 * math.pi)) > YAW_TOL:
                yaw[node] = result.yaw
                changed = True
        if not changed:
            break
    relay_poses = tuple(
        NodePose(rid, float(positions[rid][0]), float(positions[rid][1]), yaw[rid])
        for rid in (r.id if isinstance(r, NodePose) else r[0] for r in relays)
    )
    apps = tuple(NodePose(a.id, a.x, a.y, yaw[a.id]) for a in instance.applications)
    return Configuration(NodePose(GS_ID, 0.0, 0.0, yaw[GS_ID]), relay_poses, apps, dict(routes))
