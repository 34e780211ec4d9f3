"""The local search's moves: small functions from a configuration to trial configurations.

Each move proposes edited copies of a :class:`~skyhaul_opt.heuristics.working.Working`
configuration, with the touched UAVs re-yawed (Solve_Orient at relays, applications aimed at
their neighbour); it never verifies. The search (:mod:`.search`) keeps a trial only when the
verifier accepts it, so every configuration it holds is verified.

- :func:`rechain` rebuilds an application's chain behind its last shared node with the fewest
  hops its own radios allow (:mod:`.sized_chain`);
- :func:`remove_relay` routes a relay's sessions straight from its upstream to its downstream
  neighbour;
- merging two relays (any two, beyond the paper's pairs of different sessions) is the
  angular step's contraction, :class:`~skyhaul_opt.heuristics.contraction.Contractor` with
  ``any_pair=True``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator

import numpy as np

from skyhaul_opt.heuristics.lns.sized_chain import fewest_hops, sized_chain_points
from skyhaul_opt.heuristics.spacing import make_room
from skyhaul_opt.heuristics.working import Working
from skyhaul_opt.heuristics.zigzag import chain_yaw_between, half_turn
from skyhaul_opt.instance.model import GS_ID
from skyhaul_opt.margins import safe_range


def settle(trial: Working, nodes: list[str]) -> Working:
    """Re-yaw ``nodes`` with Solve_Orient (relays; the GS only if listed) and aim applications."""
    for node in nodes:
        if node in trial.position:
            trial.orient(node)
    trial.aim_applications()
    return trial


def app_chain(working: Working, app: str) -> list[str] | None:
    """The path of an application's sessions from the GS (``None`` if they differ)."""
    paths = set()
    for session in working.instance.sessions:
        if session.app == app:
            path = working.routes[session.id]
            paths.add(tuple(path if path[-1] == app else reversed(path)))
    return list(paths.pop()) if len(paths) == 1 else None


def exclusive_tail(working: Working, app: str) -> tuple[list[str], int] | None:
    """An application's chain from the GS and the index of its last shared node.

    The junction is the node nearest the application that also carries other applications'
    sessions (the GS, index 0, if none does): the relays beyond it carry only this
    application's traffic.

    Parameters
    ----------
    working
        The configuration.
    app
        The application's id.

    Returns
    -------
    tuple or None
        The chain (node ids from the GS to the application) and the junction's index in it;
        ``None`` when the application's sessions take different paths.
    """
    chain = app_chain(working, app)
    if chain is None:
        return None
    mine = {s.id for s in working.instance.sessions if s.app == app}
    junction = 0
    for k, node in enumerate(chain[1:-1], start=1):
        if not working.sessions_through(node) <= mine:
            junction = k
    return chain, junction


def routes_with_tail(
    working: Working, app: str, junction: str, tail: list[str]
) -> dict[str, list[str]]:
    """The app's sessions routed GS -> ... -> ``junction`` -> ``tail`` -> app.

    Parameters
    ----------
    working
        The configuration (each session's current path runs through ``junction``).
    app
        The application's id.
    junction
        The node on its chain where the new tail starts.
    tail
        The relays after ``junction``, towards the application.

    Returns
    -------
    dict
        The new path of each of the application's sessions, in its own direction.
    """
    routes = {}
    for session in working.instance.sessions:
        if session.app != app:
            continue
        path = working.routes[session.id]
        toward = path if path[-1] == app else path[::-1]
        head = toward[: toward.index(junction) + 1]
        new = [*head, *tail, app]
        routes[session.id] = new if path[-1] == app else new[::-1]
    return routes


def rechain(working: Working, app: str, target: float) -> Iterator[Working]:
    """Trials that rebuild ``app``'s chain behind its last shared node with fewer relays.

    Behind the junction (:func:`exclusive_tail`) the relays carry only this application's
    traffic, so their hops may be as long as ``safe_range(target * load)``. The first hop from
    the junction is tried at that length and at its current length (the junction's radio may
    be shared); both bend sides for zig-zag chains.
    """
    instance = working.instance
    found = exclusive_tail(working, app)
    if found is None:
        return
    chain, junction = found
    start, old_tail = chain[junction], chain[junction + 1 : -1]
    if not old_tail:
        return
    layout = instance.relay_radios
    delta = half_turn(layout)
    other = float(safe_range(instance.profile, target * instance.app_load(app)))
    if not math.isfinite(other):
        return
    begin, end = working.position[start], working.position[app]
    distance = float(np.hypot(*(end - begin)))
    current = float(np.hypot(*(working.position[chain[junction + 1]] - begin)))
    safety = instance.flight.safety_distance
    tried = set()
    for first in sorted({other, min(current, other)}, reverse=True):
        sized = fewest_hops(distance, first, other, delta, 1.05 * safety)
        if sized is None or sized.relays >= len(old_tail) or sized.lengths in tried:
            continue
        tried.add(sized.lengths)
        for side in (1, -1) if delta > 0 else (1,):
            points = sized_chain_points(begin, end, sized, delta, side)
            yield with_tail(working, app, start, set(old_tail), points)


def relay_placer(trial: Working, old: set[str]) -> Callable[[np.ndarray], str]:
    """A function that adds a relay near a point, the safety distance from every UAV kept.

    UAVs of ``old`` (about to be replaced) do not count; each relay placed counts for the next.
    """
    placed = np.array([p for n, p in trial.position.items() if n not in old]).reshape(-1, 2)
    safety = trial.instance.flight.safety_distance

    def place(point: np.ndarray) -> str:
        nonlocal placed
        point = make_room(point, placed, safety)
        placed = np.vstack([placed, point])
        return trial.add_relay(point)

    return place


def yaw_chain(trial: Working, nodes: list[str], skip: frozenset[str] = frozenset()) -> None:
    """Give each interior relay of the path ``nodes`` its chain yaw between its neighbours."""
    for k in range(1, len(nodes) - 1):
        if nodes[k] in skip:
            continue
        before, here, after = (trial.position[nodes[k + d]] for d in (-1, 0, 1))
        trial.yaw[nodes[k]] = chain_yaw_between(trial.instance.relay_radios, before, here, after)


def with_tail(
    working: Working, app: str, junction: str, old: set[str], points: np.ndarray
) -> Working:
    """A trial whose relays ``old`` behind ``junction`` give way to new ones at ``points``."""
    trial = working.copy()
    place = relay_placer(trial, old)
    tail = [place(point) for point in points]
    trial.set_routes(routes_with_tail(trial, app, junction, tail))
    yaw_chain(trial, [junction, *tail, app])
    return settle(trial, [junction] if junction != GS_ID else [])


def remove_relay(working: Working, relay: str) -> Iterator[Working]:
    """Trials that drop ``relay`` and re-yaw its neighbours (the GS only in a second trial).

    Each session through it goes straight from its neighbour before it to the one after it.
    """
    routes = {}
    for sid, path in working.routes.items():
        if relay in path:
            routes[sid] = [n for n in path if n != relay]
    if not routes:
        return
    around = sorted(working.neighbours(relay))
    relays = [n for n in around if n in working.relays]
    trial = working.copy()
    trial.set_routes(routes)  # a simple path stays simple without one of its nodes
    yield settle(trial.copy(), relays)
    if GS_ID in around:
        yield settle(trial, [*relays, GS_ID, *relays])
