"""Steiner-MST: a minimum spanning tree with relays inserted on long edges (ignores demands).

The paper's baseline (section "Large Scale Simulations"): "Steiner-MST provides a heuristic
construction by finding the minimum spanning tree, connecting application UAVs to the GS UAV,
then adding Relay UAVs to the paths computed based on the maximum communication length of each
UAV. However, such Steiner solutions do not account for routing of traffic demands."

Construction: the Euclidean MST over the GS and the applications, rooted at the GS; every edge
longer than the maximum hop length (default: the aligned range at the threshold) gets relays
spaced evenly along it (zig-zagging for relays without opposite radios, so that their links
sit on boresights); routes follow the tree; yaws come from Solve_Orient. Two departures from
the paper, both needed for a configuration the verifier accepts: application UAVs do not relay
(DESIGN §3), so where the tree passes through an application a relay is placed beside it, and
a link left without capacity by its angles is split by a relay at its midpoint until every link
exists. ``statistics["mst_relays"]`` is the paper's count: relays on the tree's edges only.

Edges: the default maximum hop is :func:`~skyhaul_opt.margins.safe_range` of the threshold
(the aligned range with the capacity margin), so that no long edge is split into links exactly
at the threshold; and a hub relay that would fall within the safety distance of the GS or of
another UAV (an application close to the GS, say) is turned around its application until it
is clear of every UAV placed so far.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy.sparse.csgraph import breadth_first_order, minimum_spanning_tree

from skyhaul_opt.configuration.model import PathShare, SolverOutput
from skyhaul_opt.errors import NoSolutionError
from skyhaul_opt.heuristics.orient_all import orient_configuration
from skyhaul_opt.heuristics.spacing import make_room
from skyhaul_opt.heuristics.zigzag import chain_points, half_turn, hops_for_length
from skyhaul_opt.instance.model import GS_ID, Instance
from skyhaul_opt.instance.naming import relay_namer
from skyhaul_opt.margins import safe_range
from skyhaul_opt.verifier import verify

MAX_SPLITS = 12
HUB_GAP = 1.5  # hub relays sit this many safety distances from their application
HUB_CLEAR = 1.05  # ... and at least this many from every other UAV placed before them
HUB_TURN_DEG = 15.0  # the hub turns around its application in steps of this


def hub_point(
    point: np.ndarray, toward: np.ndarray, placed: np.ndarray, safety: float
) -> np.ndarray:
    """Where a hub relay goes: ``HUB_GAP`` safety distances from its application.

    It sits towards the application's parent unless that is within ``HUB_CLEAR`` safety
    distances of a UAV already placed (the GS, when the application is close to it); then it
    turns around the application, alternately to either side, until it is clear.

    Parameters
    ----------
    point
        The application's position.
    toward
        The parent's position (the preferred direction).
    placed
        Positions already taken (the GS, the applications, earlier relays), shape ``(n, 2)``.
    safety
        The safety distance (m).

    Returns
    -------
    numpy.ndarray
        The hub position (the preferred one if no turn clears every UAV).
    """
    point = np.asarray(point, dtype=float)
    heading = math.atan2(toward[1] - point[1], toward[0] - point[0])
    steps = int(180.0 // HUB_TURN_DEG)
    turns = [0.0] + [sign * k * HUB_TURN_DEG for k in range(1, steps + 1) for sign in (1, -1)]
    first = None
    for turn in turns:
        angle = heading + math.radians(turn)
        hub = point + HUB_GAP * safety * np.array([math.cos(angle), math.sin(angle)])
        first = hub if first is None else first
        gaps = np.hypot(*(placed - hub).T)
        if not len(gaps) or gaps.min() >= HUB_CLEAR * safety:
            return hub
    assert first is not None  # turns starts with 0.0
    return first


def spanning_tree(points: np.ndarray) -> np.ndarray:
    """Parent of every point in the Euclidean MST rooted at point 0 (-1 for the root)."""
    delta = points[:, None, :] - points[None, :, :]
    dist = np.hypot(delta[..., 0], delta[..., 1])
    tree = minimum_spanning_tree(dist)
    tree = tree + tree.T
    _, parent = breadth_first_order(tree, 0, directed=False, return_predecessors=True)
    parent[0] = -1
    return parent


def mst_relay_count(points: np.ndarray, parent: np.ndarray, max_hop: float) -> int:
    """The paper's Steiner-MST count: relays evenly on every tree edge longer than max_hop."""
    count = 0
    for child, up in enumerate(parent):
        if up >= 0:
            length = float(np.hypot(*(points[child] - points[up])))
            count += max(0, math.ceil(length / max_hop - 1e-9) - 1)
    return count


def solve_steiner_mst(instance: Instance, max_hop_m: float | None = None) -> SolverOutput:
    """Run the Steiner-MST baseline.

    Parameters
    ----------
    instance
        The instance.
    max_hop_m
        Longest link; default the aligned range at the connectivity threshold plus the
        capacity margin (:func:`~skyhaul_opt.margins.safe_range`).

    Raises
    ------
    NoSolutionError
        When no valid configuration results (a link that no split makes exist).
    """
    profile = instance.profile
    max_hop = float(safe_range(profile, profile.threshold)) if max_hop_m is None else max_hop_m
    if not max_hop > 0:
        raise NoSolutionError(f"{instance.source}: steiner-mst: the maximum hop must be > 0")
    delta = half_turn(instance.relay_radios)
    apps = instance.applications
    points = np.vstack([[0.0, 0.0], instance.app_positions])
    names = [GS_ID] + [a.id for a in apps]
    parent = spanning_tree(points)
    has_children = {int(p) for p in parent if p > 0}

    relays: list[tuple[str, float, float]] = []
    safety = instance.flight.safety_distance
    relay_name = relay_namer(instance)

    def new_relay(point) -> str:
        # relays of edges that meet (at a hub or the GS) may fall closer than the safety
        # distance: only those move, so every layout that was valid stays as it is
        point = np.asarray(point, dtype=float)
        placed = np.vstack([points, np.array([r[1:] for r in relays]).reshape(-1, 2)])
        if np.min(np.hypot(*(placed - point).T)) < safety:
            point = make_room(point, placed, safety)
        rid = relay_name(len(relays) + 1)
        relays.append((rid, float(point[0]), float(point[1])))
        return rid

    # where the tree passes through an application, its traffic goes through a hub beside it
    anchor = {0: GS_ID}
    anchor_point = {0: points[0]}
    for node in range(1, len(points)):
        if node in has_children:
            placed = np.vstack([points, np.array([r[1:] for r in relays]).reshape(-1, 2)])
            anchor_point[node] = hub_point(points[node], points[parent[node]], placed, safety)
            anchor[node] = new_relay(anchor_point[node])
        else:
            anchor_point[node] = points[node]
            anchor[node] = names[node]

    # every tree edge from a node's anchor up to its parent's anchor, with relays on long edges
    edge_path: dict[int, list[str]] = {}
    for node in range(1, len(points)):
        start, end = anchor_point[node], anchor_point[parent[node]]
        length = float(np.hypot(*(end - start)))
        hops = hops_for_length(length, max_hop, delta) if length > max_hop else 1
        inner = chain_points(start, end, hops, delta)
        edge_path[node] = [new_relay(p) for p in inner]

    routes = {}
    for session in instance.sessions:
        node = names.index(session.app)
        path = [session.app] + ([anchor[node]] if anchor[node] != session.app else [])
        while node != 0:
            path += edge_path[node] + [anchor[parent[node]]]
            node = parent[node]
        if session.direction == "downstream":
            path.reverse()
        routes[session.id] = (PathShare(tuple(path), 1.0),)

    configuration = orient_configuration(instance, relays, routes)
    for _ in range(MAX_SPLITS):
        report = verify(instance, configuration, target=0.0, fairness=False)
        dead = [link for link in report.links if link.capacity <= 0]
        if report.feasible or not dead:
            break
        positions = {n.id: (n.x, n.y) for n in configuration.nodes.values()}
        relays = [(r.id, r.x, r.y) for r in configuration.relays]
        split = {}
        for link in dead:
            (ux, uy), (vx, vy) = positions[link.u], positions[link.v]
            split[frozenset((link.u, link.v))] = new_relay(((ux + vx) / 2, (uy + vy) / 2))
        routes = {}
        for sid, shares in configuration.routes.items():
            path = list(shares[0].path)
            longer = [path[0]]
            for u, v in itertools.pairwise(path):
                middle = split.get(frozenset((u, v)))
                longer += [middle, v] if middle else [v]
            routes[sid] = (PathShare(tuple(longer), 1.0),)
        configuration = orient_configuration(instance, relays, routes)
    report = verify(instance, configuration, target=0.0, fairness=False)
    if not report.feasible:
        raise NoSolutionError(
            f"{instance.source}: steiner-mst: no valid configuration: {'; '.join(report.reasons)}"
        )
    statistics = {
        "mst_relays": mst_relay_count(points, parent, max_hop),
        "hub_relays": len(has_children),
        "max_hop_m": max_hop,
    }
    return SolverOutput(configuration, {"max_hop_m": max_hop}, statistics)
