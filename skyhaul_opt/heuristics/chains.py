"""Relay chains of the radial step, built from chain plans, verified and repaired.

One chain per application, from the GS along its plan (hops and bend side, :mod:`.zigzag`),
relays nudged apart to keep the safety distance (:mod:`.spacing`) and yawed so that both links
sit on boresights. A chain set the verifier rejects is repaired: sessions on failing radios and
links get a hop more; a chain whose relay crowds another chain's bends to its other side, or
takes a hop more if it already did.
"""

from __future__ import annotations

import math

import numpy as np

from skyhaul_opt.configuration.model import Configuration, NodePose, PathShare
from skyhaul_opt.geometry import TWO_PI
from skyhaul_opt.heuristics.sector_planner import ChainPlan
from skyhaul_opt.heuristics.spacing import make_room
from skyhaul_opt.heuristics.zigzag import chain_points, chain_yaw_between, half_turn
from skyhaul_opt.instance.model import GS_ID, Instance
from skyhaul_opt.instance.naming import relay_namer
from skyhaul_opt.verifier import verify

MAX_REPAIRS = 12


def build_chains(instance: Instance, gs_yaw: float, plans: dict[str, ChainPlan]) -> Configuration:
    """The configuration of one relay chain per application (shared by its sessions)."""
    delta = half_turn(instance.relay_radios)
    layout = instance.relay_radios
    name = relay_namer(instance)
    relays: list[NodePose] = []
    chain_of: dict[str, list[str]] = {}
    placed = np.vstack([np.zeros(2), instance.app_positions])
    for app in instance.applications:
        plan = plans[app.id]
        points: np.ndarray | list[np.ndarray] = chain_points(
            np.zeros(2), app.position, plan.hops, delta, plan.side
        )
        moved: list[np.ndarray] = []
        for point in points:
            point = make_room(point, placed, instance.flight.safety_distance)
            placed = np.vstack([placed, point])
            moved.append(point)
        points = moved
        nodes = [np.zeros(2), *points, app.position]
        ids = []
        for k, point in enumerate(points, start=1):
            yaw = chain_yaw_between(layout, nodes[k - 1], point, nodes[k + 1])
            rid = name(len(relays) + 1)
            relays.append(NodePose(rid, float(point[0]), float(point[1]), yaw))
            ids.append(rid)
        chain_of[app.id] = ids
    apps = []
    positions = {r.id: (r.x, r.y) for r in relays}
    for app in instance.applications:
        ids = chain_of[app.id]
        tx, ty = positions[ids[-1]] if ids else (0.0, 0.0)
        apps.append(NodePose(app.id, app.x, app.y, math.atan2(ty - app.y, tx - app.x)))
    routes = {}
    for session in instance.sessions:
        path = [session.app, *reversed(chain_of[session.app]), GS_ID]
        if session.direction == "downstream":
            path.reverse()
        routes[session.id] = (PathShare(tuple(path), 1.0),)
    return Configuration(
        NodePose(GS_ID, 0.0, 0.0, gs_yaw % TWO_PI), tuple(relays), tuple(apps), routes
    )


def _failing_apps(instance: Instance, configuration: Configuration, report) -> set[str]:
    """Applications whose routes cross a link without capacity or an overloaded radio."""
    bad_links = {frozenset((link.u, link.v)) for link in report.links if link.capacity <= 0}
    for radio in report.radios:
        if radio.overloaded:
            bad_links.update(frozenset(edge) for edge in radio.links)
    failing = set()
    session_app = {s.id: s.app for s in instance.sessions}
    for sid, shares in configuration.routes.items():
        for share in shares:
            if any(
                frozenset(e) in bad_links for e in zip(share.path, share.path[1:], strict=False)
            ):
                failing.add(session_app[sid])
    return failing


def _crowded_apps(instance: Instance, configuration: Configuration) -> set[str]:
    """Applications whose chain has a relay too close to a relay of an earlier chain."""
    owner: dict[str, str] = {}
    for session in instance.sessions:
        for node in configuration.path(session.id):
            owner.setdefault(node, session.app)
    relays = configuration.relays
    points = np.array([[r.x, r.y] for r in relays]).reshape(-1, 2)
    order = {a.id: k for k, a in enumerate(instance.applications)}
    crowded = set()
    for a in range(len(relays)):
        gaps = np.hypot(*(points[a + 1 :] - points[a]).T)
        for b in np.flatnonzero(gaps < instance.flight.safety_distance) + a + 1:
            first, second = owner[relays[a].id], owner[relays[int(b)].id]
            crowded.add(max(first, second, key=order.__getitem__))
    return crowded


def realize(instance: Instance, yaw: float, plans: dict[str, ChainPlan], target: float):
    """Build and verify, repairing: returns (configuration, plans, report) or None.

    Sessions on failing radios or links get a hop more; a chain whose relay crowds another
    chain's bends to its other side, or takes a hop more if it already did.
    """
    plans = dict(plans)
    flipped: set[str] = set()
    delta = half_turn(instance.relay_radios)
    for _ in range(MAX_REPAIRS):
        configuration = build_chains(instance, yaw, plans)
        report = verify(instance, configuration, target=target, fairness=False)
        if report.feasible:
            return configuration, plans, report
        failing = _failing_apps(instance, configuration, report)
        crowded = _crowded_apps(instance, configuration)
        if not failing and not crowded:
            return None  # nothing that more hops or another bend can fix
        for app in sorted(failing):
            plans[app] = ChainPlan(plans[app].hops + 1, plans[app].side)
        for app in sorted(crowded - failing):
            plan = plans[app]
            if delta > 0 and app not in flipped:
                flipped.add(app)
                plans[app] = ChainPlan(plan.hops, -plan.side)
            else:
                plans[app] = ChainPlan(plan.hops + 1, plan.side)
    return None
