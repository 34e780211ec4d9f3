"""Structural checks: who is where, and whether every route is a proper path.

These checks need no capacity model. They find: a GS away from the origin, application UAVs
missing, unknown or moved, too many relays, UAVs closer than the safety distance, sessions
without a route, and paths that do not start or end where they must, revisit a node, use a
node that is not deployed, or pass through an application UAV or the GS.
"""

from __future__ import annotations

import math

import numpy as np

from skyhaul_opt.configuration.model import Configuration, PathShare
from skyhaul_opt.instance.model import GS_ID, Instance, Session
from skyhaul_opt.verifier.tolerances import Tolerances


def duplicate_ids(configuration: Configuration) -> list[str]:
    """Ids used by more than one UAV (then positions are ambiguous)."""
    ids = [configuration.ground_station.id]
    ids += [n.id for n in (*configuration.relays, *configuration.applications)]
    return sorted({i for i in ids if ids.count(i) > 1})


def placement_problems(
    instance: Instance, configuration: Configuration, tol: Tolerances
) -> list[str]:
    """Problems with the set of UAVs and their positions."""
    problems = []
    gs = configuration.ground_station
    if gs.id != GS_ID:
        problems.append(f'the ground station must have id "{GS_ID}", got "{gs.id}"')
    if math.hypot(gs.x, gs.y) > tol.position_m:
        problems.append(f"the ground station is at ({gs.x:.3f}, {gs.y:.3f}), not the origin")
    placed = {a.id: a for a in configuration.applications}
    for app in instance.applications:
        pose = placed.get(app.id)
        if pose is None:
            problems.append(f"application {app.id} is missing from the configuration")
        elif math.hypot(pose.x - app.x, pose.y - app.y) > tol.position_m:
            problems.append(
                f"application {app.id} is at ({pose.x:.3f}, {pose.y:.3f}), but the instance"
                f" places it at ({app.x:.3f}, {app.y:.3f})"
            )
    for extra in sorted(placed.keys() - instance.application_index.keys()):
        problems.append(f"application {extra} is not in the instance")
    if instance.max_relays is not None and configuration.relay_count > instance.max_relays:
        problems.append(
            f"{configuration.relay_count} relays deployed, the fleet has {instance.max_relays}"
        )
    nodes = list(configuration.nodes.values())
    limit = instance.flight.safety_distance
    points = np.array([[n.x, n.y] for n in nodes])
    gaps = np.hypot(*(points[:, None, :] - points[None, :, :]).transpose(2, 0, 1))
    for a, b in zip(*np.nonzero(np.triu(gaps < limit, k=1)), strict=True):
        problems.append(
            f"{nodes[a].id} and {nodes[b].id} are {gaps[a, b]:.2f} m apart, closer than the"
            f" safety distance {limit:g} m"
        )
    return problems


def path_problems(session: Session, share: PathShare, configuration: Configuration) -> list[str]:
    """Problems with one path of one session."""
    path = share.path
    label = f"session {session.id}: route {'-'.join(path)}"
    problems = []
    if len(path) < 2:
        return [f"{label}: a route needs at least two nodes"]
    if path[0] != session.source:
        problems.append(f"{label}: does not start at {session.source}")
    if path[-1] != session.sink:
        problems.append(f"{label}: does not end at {session.sink}")
    relay_ids = {r.id for r in configuration.relays}
    for node in sorted(set(path) - configuration.nodes.keys()):
        problems.append(f"{label}: uses {node}, which is not deployed")
    for node in sorted({n for n in path if path.count(n) > 1}):
        problems.append(f"{label}: visits {node} more than once")
    for node in path[1:-1]:
        if node in configuration.nodes and node not in relay_ids:
            problems.append(f"{label}: passes through {node}, which is not a relay")
    return problems


def route_problems(
    instance: Instance, configuration: Configuration, tol: Tolerances
) -> tuple[list[str], set[str]]:
    """Problems with the routes, and the ids of sessions whose routes are broken."""
    problems = []
    broken = set()
    known = {s.id for s in instance.sessions}
    for extra in sorted(configuration.routes.keys() - known):
        problems.append(f"route for {extra}, which is not a session of the instance")
    for session in instance.sessions:
        shares = configuration.routes.get(session.id)
        if not shares:
            problems.append(f"session {session.id} has no route")
            broken.add(session.id)
            continue
        found = []
        for share in shares:
            found += path_problems(session, share, configuration)
            if not share.fraction > 0:
                found.append(f"session {session.id}: a path carries fraction {share.fraction}")
        total = sum(share.fraction for share in shares)
        if abs(total - 1.0) > tol.fraction_abs:
            found.append(f"session {session.id}: path fractions sum to {total:.9g}, not 1")
        if found:
            broken.add(session.id)
            problems += found
    return problems, broken
