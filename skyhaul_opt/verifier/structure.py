"""Structural checks: who is where, and whether every route is a proper path.

These checks need no capacity model. They find: a GS away from the origin (or, on a multi-GS
instance, away from its site, not a site, or a fixed site left out), application UAVs missing,
unknown or moved, too many relays, UAVs closer than the safety distance, sessions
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
    ids = [n.id for n in configuration.ground_stations]
    ids += [n.id for n in (*configuration.relays, *configuration.applications)]
    return sorted({i for i in ids if ids.count(i) > 1})


def placement_problems(
    instance: Instance, configuration: Configuration, tol: Tolerances
) -> list[str]:
    """Problems with the set of UAVs and their positions."""
    problems = (
        _sites_problems(instance, configuration, tol)
        if instance.multi_gs
        else _single_gs_problems(configuration, tol)
    )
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


def _single_gs_problems(configuration: Configuration, tol: Tolerances) -> list[str]:
    """The one GS, ``"GS"`` at the origin, and no other."""
    problems = []
    gs = configuration.ground_station
    if gs.id != GS_ID:
        problems.append(f'the ground station must have id "{GS_ID}", got "{gs.id}"')
    if math.hypot(gs.x, gs.y) > tol.position_m:
        problems.append(f"the ground station is at ({gs.x:.3f}, {gs.y:.3f}), not the origin")
    for other in configuration.other_ground_stations:
        problems.append(f"ground station {other.id}: the instance has one ground station")
    return problems


def _sites_problems(instance: Instance, configuration: Configuration, tol: Tolerances) -> list[str]:
    """Every GS of the configuration at a site of the instance; every fixed site used."""
    problems = []
    sites = instance.site_index
    used = {gs.id for gs in configuration.ground_stations}
    for gs in configuration.ground_stations:
        site = sites.get(gs.id)
        if site is None:
            problems.append(f"ground station {gs.id} is not a site of the instance")
        elif math.hypot(gs.x - site.x, gs.y - site.y) > tol.position_m:
            problems.append(
                f"ground station {gs.id} is at ({gs.x:.3f}, {gs.y:.3f}), but its site is at"
                f" ({site.x:.3f}, {site.y:.3f})"
            )
    for site in instance.sites:
        if site.fixed and site.id not in used:
            problems.append(f"fixed ground station {site.id} is not in the configuration")
    for node in (*configuration.relays, *configuration.applications):
        if node.id in sites:
            problems.append(f"{node.id} is the id of a ground-station site, not of a relay")
    return problems


def path_problems(
    session: Session,
    share: PathShare,
    configuration: Configuration,
    stations: frozenset[str] = frozenset({GS_ID}),
) -> list[str]:
    """Problems with one path of one session.

    A session's GS end is any of ``stations``: ``"GS"`` on a single-GS instance, the
    configuration's GSs on a multi-GS one.
    """
    path = share.path
    label = f"session {session.id}: route {'-'.join(path)}"
    problems = []
    if len(path) < 2:
        return [f"{label}: a route needs at least two nodes"]
    upstream = session.direction == "upstream"
    start_ok = path[0] == session.app if upstream else path[0] in stations
    end_ok = path[-1] in stations if upstream else path[-1] == session.app
    some_gs = "a ground station" if len(stations) > 1 else next(iter(stations))
    if not start_ok:
        problems.append(f"{label}: does not start at {session.app if upstream else some_gs}")
    if not end_ok:
        problems.append(f"{label}: does not end at {some_gs if upstream else session.app}")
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
    stations = frozenset({GS_ID})
    if instance.multi_gs:
        stations = frozenset(gs.id for gs in configuration.ground_stations)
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
            found += path_problems(session, share, configuration, stations)
            if not share.fraction > 0:
                found.append(f"session {session.id}: a path carries fraction {share.fraction}")
        total = sum(share.fraction for share in shares)
        if abs(total - 1.0) > tol.fraction_abs:
            found.append(f"session {session.id}: path fractions sum to {total:.9g}, not 1")
        if found:
            broken.add(session.id)
            problems += found
    return problems, broken
