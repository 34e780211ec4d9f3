"""The multi-sink MILP's optimum equals exhaustive enumeration scored by the verifier (issue 16).

Tiny two-GS instances: a fixed GS at the origin and a second site, a candidate (sometimes
fixed, sometimes with an uplink below the total demand, sometimes with unlimited radios), 1-2
applications between and around them, 6 candidate relay sites near the GS-application
segments and 2-3 yaws per node. The score is the relays plus ``gs_cost`` per candidate used
(0, or 1.5 so that a candidate must save two relays).

The enumeration covers every set of candidate GSs, every subset of at most two relay sites,
every yaw of every GS and relay, and

- non-splittable: every routing of each session over a simple path through the chosen relays
  to any GS in use (applications aim at their first hop; an application with two sessions
  aims at one), each configuration checked by :func:`skyhaul_opt.verifier.verify`;
- splittable: every aim of every application (its first hop); the links and their capacities
  are the verifier's own (:func:`~skyhaul_opt.verifier.links.evaluate_links` on every path at
  once), a linear program over path fractions decides whether the target is reachable, and
  the configuration it gives is checked by the verifier.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.optimize import linprog

from skyhaul_opt.configuration import Configuration, NodePose, PathShare
from skyhaul_opt.formulations.grid import Discretization, GridParameters, uniform_yaws
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.verifier import verify
from skyhaul_opt.verifier.links import evaluate_links, group_radios

LIMIT = 2  # relays, in the MILP (a fleet row) and in the enumeration
SITES = 5


def _polar(r: float, theta_deg: float) -> tuple[float, float]:
    return r * math.cos(math.radians(theta_deg)), r * math.sin(math.radians(theta_deg))


def two_gs_instance(index: int):
    """A fixed GS at the origin and a second site 550-800 m away; 1-2 apps between them.

    Every fourth case is one application whose demand exceeds both GSs' uplinks: it must split
    over both, which only a shared first relay allows (the non-splittable MILP finds nothing).
    """
    rng = np.random.default_rng(16_000 + index)
    bearing = rng.uniform(0, 360)
    second = _polar(rng.uniform(550, 800), bearing)
    split_case = index % 4 == 3
    apps = []
    if split_case:
        second = _polar(rng.uniform(400, 460), bearing)
    for k in range(1 if split_case else 1 + index % 2):
        t = 0.5 if split_case else rng.uniform(0.3, 0.7)
        offset = _polar(rng.uniform(30, 60) if split_case else rng.uniform(60, 180),
                        bearing + (90 if k == 0 else -90))  # fmt: skip
        x, y = second[0] * t + offset[0], second[1] * t + offset[1]
        direction = "both" if index % 5 == 2 and k == 0 and not split_case else "upstream"
        demand = float(rng.uniform(200, 350 if direction == "both" else 600))
        if split_case:
            demand = float(rng.uniform(300, 380))
        apps.append({"id": f"A{k}", "x": x, "y": y, "demand_mbps": demand, "direction": direction})
    total = sum(a["demand_mbps"] * (2 if a["direction"] == "both" else 1) for a in apps)
    first: dict = {"id": "GS", "x": 0, "y": 0, "radios": 2, "fixed": True}
    other: dict = {"id": "G2", "x": second[0], "y": second[1], "radios": 2}
    if index % 7 == 6:
        first["radios"] = "unlimited"
    if index % 4 == 1:
        other["radios"] = "unlimited"
    if index % 3 == 2:
        other["uplink_mbps"] = round(0.6 * total, 1)
    if split_case:
        first["uplink_mbps"] = other["uplink_mbps"] = round(0.6 * total, 1)
    if index % 6 == 5:
        other["fixed"] = True
    document = {
        "name": f"tiny-two-gs-{index}",
        "radio_profile": "wap60g-paper",
        "ground_stations": [first, other],
        "relays": {"radios": 3 if index % 3 == 0 or split_case else 2},
        "applications": apps,
    }
    return instance_from_document(document, source=f"tiny-two-gs-{index}.json")


def two_gs_grid(instance, index: int, yaws: int) -> Discretization:
    """``SITES`` jittered points on the segments from each GS to each application.

    In a split case the first is 40 m from the application towards the line between the GSs,
    where one relay can reach both.
    """
    rng = np.random.default_rng(17_000 + index)
    stations = [s.position for s in instance.sites]
    apps = instance.app_positions
    pairs = [(g, a) for g in stations for a in apps]
    points: list[np.ndarray] = []
    if index % 4 == 3:
        middle = (stations[0] + stations[1]) / 2
        points.append(apps[0] + 40.0 * (middle - apps[0]) / np.hypot(*(middle - apps[0])))
    while len(points) < SITES:
        g, a = pairs[len(points) % len(pairs)]
        along = a - g
        normal = np.array([-along[1], along[0]]) / np.hypot(*along)
        point = g + along * rng.uniform(0.3, 0.7) + normal * rng.uniform(-50, 50)
        gaps = [np.hypot(*(point - q)) for q in [*stations, *apps, *points]]
        if min(gaps) >= instance.flight.safety_distance:
            points.append(point)
    station_yaws = tuple(uniform_yaws(s.radios, yaws) for s in instance.sites)
    return Discretization(
        sites=np.array(points),
        seeded=np.zeros(len(points), dtype=bool),
        gs_yaws=station_yaws[0],
        site_yaws=[uniform_yaws(instance.relay_radios, yaws) for _ in points],
        parameters=GridParameters(yaw_count=yaws),
        ground_station_yaws=station_yaws,
    )


def _paths(session, relays, stations):
    """Every simple path of the session through an ordered subset of the relays, any GS."""
    for gs in stations:
        for length in range(len(relays) + 1):
            for middle in itertools.permutations(relays, length):
                path = (session.app, *middle, gs)
                yield path if session.direction == "upstream" else tuple(reversed(path))


def _out_of_reach(instance, position, path, load):
    """True when a link of the path cannot carry ``load`` even perfectly aligned."""
    floor = max(load, instance.profile.threshold)
    return any(
        instance.profile.aligned(math.dist(position[u], position[v])) < floor - 1e-9
        for u, v in itertools.pairwise(path)
    )


def _first_hop(session, path):
    return path[1] if session.direction == "upstream" else path[-2]


def _stations(instance, used):
    """The GS poses of a configuration using these sites, yaws to be filled in."""
    return [s for s in instance.sites if s.fixed or s.id in used]


def _candidate_sets(instance):
    candidates = [s.id for s in instance.sites if not s.fixed]
    for size in range(len(candidates) + 1):
        yield from itertools.combinations(candidates, size)


def _yaw_choices(instance, grid, stations, names, subset):
    index = {s.id: k for k, s in enumerate(instance.sites)}
    gs_sets = [grid.yaws_of_gs(index[s.id]) for s in stations]
    relay_sets = [grid.site_yaws[i] for i in subset]
    for gs_yaws in itertools.product(*gs_sets):
        for relay_yaws in itertools.product(*relay_sets):
            poses = [NodePose(s.id, s.x, s.y, y) for s, y in zip(stations, gs_yaws, strict=True)]
            relays = [
                NodePose(n, *grid.sites[i], y)
                for n, i, y in zip(names, subset, relay_yaws, strict=True)
            ]
            yield poses, relays


def _aimed_apps(instance, position, first_hop):
    apps = []
    for app in instance.applications:
        tx, ty = position[first_hop[app.id]]
        apps.append(NodePose(app.id, app.x, app.y, math.atan2(ty - app.y, tx - app.x)))
    return tuple(apps)


def _score(instance, configuration, gs_cost):
    used = sum(1 for g in configuration.ground_stations if not instance.site_index[g.id].fixed)
    return configuration.relay_count + gs_cost * used


def _positions(instance, grid, names, subset):
    position = {s.id: (s.x, s.y) for s in instance.sites}
    position.update({a.id: (a.x, a.y) for a in instance.applications})
    position.update({n: tuple(grid.sites[i]) for n, i in zip(names, subset, strict=True)})
    return position


def _topologies(instance, grid):
    """(used candidates, relay names, relay site indices) for every choice."""
    for used in _candidate_sets(instance):
        for size in range(LIMIT + 1):
            for subset in itertools.combinations(range(len(grid.sites)), size):
                yield used, [f"R{k}" for k in range(size)], subset


def brute_force_unsplit(instance, grid, target, gs_cost):
    """Least score of a verified non-splittable configuration, or None."""
    best = None
    for used, names, subset in _topologies(instance, grid):
        stations = _stations(instance, used)
        ids = [s.id for s in stations]
        position = _positions(instance, grid, names, subset)
        per_session = [
            [
                p
                for p in _paths(s, names, ids)
                if not _out_of_reach(instance, position, p, target * s.demand)
            ]
            for s in instance.sessions
        ]
        for routing in itertools.product(*per_session):
            first_hop: dict[str, str] = {}
            if any(
                first_hop.setdefault(s.app, _first_hop(s, p)) != _first_hop(s, p)
                for s, p in zip(instance.sessions, routing, strict=True)
            ) or not _split_possible_aligned(instance, position, [[p] for p in routing], target):
                continue
            routes = {
                s.id: (PathShare(p, 1.0),) for s, p in zip(instance.sessions, routing, strict=True)
            }
            apps = _aimed_apps(instance, position, first_hop)
            for poses, relays in _yaw_choices(instance, grid, stations, names, subset):
                configuration = Configuration(
                    poses[0], tuple(relays), apps, routes, tuple(poses[1:])
                )
                score = _score(instance, configuration, gs_cost)
                if best is not None and score >= best:
                    continue
                if verify(instance, configuration, target=target, fairness=False).feasible:
                    best = score
    return best


def _best_split(instance, configuration, paths, target):
    """Path fractions reaching the target on this configuration's links, or None (an LP)."""
    links = evaluate_links(instance, configuration, set())
    index = {frozenset((link.u, link.v)): k for k, link in enumerate(links)}
    columns = [(k, p) for k, ps in enumerate(paths) for p in ps]
    demand = [s.demand for s in instance.sessions]
    rows, bounds = [], []
    for members in group_radios(links).values():
        row = np.zeros(len(columns))
        for c, (k, path) in enumerate(columns):
            for u, v in itertools.pairwise(path):
                e = index[frozenset((u, v))]
                if e in members:
                    capacity = links[e].capacity
                    row[c] += math.inf if capacity <= 0 else target * demand[k] / capacity
        rows.append(row)
        bounds.append(1.0)
    for site in instance.sites:
        if site.uplink is not None:
            rows.append(
                np.array([target * demand[k] * (site.id in p) for k, p in columns], dtype=float)
            )
            bounds.append(site.uplink)
    usable = np.all(np.isfinite(rows), axis=0) if rows else np.ones(len(columns), dtype=bool)
    a_ub = np.nan_to_num(np.array(rows), posinf=0.0) if rows else None
    a_eq = np.array([[float(k == s and usable[c]) for c, (k, _) in enumerate(columns)]
                     for s in range(len(paths))])  # fmt: skip
    result = linprog(
        np.zeros(len(columns)),
        A_ub=a_ub,
        b_ub=bounds or None,
        A_eq=a_eq,
        b_eq=np.ones(len(paths)),
        bounds=[(0, 1 if u else 0) for u in usable],
        method="highs",
    )
    if result.status != 0:
        return None
    routes = {}
    for k, session in enumerate(instance.sessions):
        shares = [(p, f) for (s, p), f in zip(columns, result.x, strict=True) if s == k]
        kept = [(p, f) for p, f in shares if f > 1e-9]
        total = sum(f for _, f in kept)
        routes[session.id] = tuple(PathShare(p, f / total) for p, f in kept)
    return routes


def _split_possible_aligned(instance, position, paths, target):
    """Whether path fractions reach the target with every link aligned and on its own radio.

    A relaxation of every yaw choice (capacity falls with the off-boresight angle, and sharing
    a radio only adds constraints), so when it fails no yaw choice of the topology can work.
    With one path per session it checks a non-splittable routing's link loads and uplinks.
    """
    profile = instance.profile
    assert profile.b <= 0 and profile.c <= 0 and profile.e <= 0  # what makes it a relaxation
    columns = [(k, p) for k, ps in enumerate(paths) for p in ps]
    demand = [s.demand for s in instance.sessions]
    links = sorted({frozenset(e) for _, p in columns for e in itertools.pairwise(p)}, key=sorted)
    rows, bounds = [], []
    for link in links:
        u, v = sorted(link)
        rows.append(
            [target * demand[k] * (link in {frozenset(e) for e in itertools.pairwise(p)})
             for k, p in columns]
        )  # fmt: skip
        bounds.append(float(profile.aligned(math.dist(position[u], position[v]))))
    for site in instance.sites:
        if site.uplink is not None:
            rows.append([target * demand[k] * (site.id in p) for k, p in columns])
            bounds.append(site.uplink)
    a_eq = [[float(k == s) for k, _ in columns] for s in range(len(paths))]
    result = linprog(
        np.zeros(len(columns)),
        A_ub=np.array(rows),
        b_ub=bounds,
        A_eq=np.array(a_eq),
        b_eq=np.ones(len(paths)),
        bounds=[(0, 1)] * len(columns),
        method="highs",
    )
    return result.status == 0


def brute_force_split(instance, grid, target, gs_cost):
    """Least score of a verified splittable configuration, or None."""
    best = None
    for used, names, subset in _topologies(instance, grid):
        stations = _stations(instance, used)
        ids = [s.id for s in stations]
        position = _positions(instance, grid, names, subset)
        hops = [*names, *ids]
        for aims in itertools.product(hops, repeat=len(instance.applications)):
            first_hop = {a.id: h for a, h in zip(instance.applications, aims, strict=True)}
            paths = [
                [
                    p
                    for p in _paths(s, names, ids)
                    if _first_hop(s, p) == first_hop[s.app]
                    and not _out_of_reach(instance, position, p, 0.0)
                ]
                for s in instance.sessions
            ]
            if not all(paths) or not _split_possible_aligned(instance, position, paths, target):
                continue
            everywhere = {
                s.id: tuple(PathShare(p, 1.0 / len(ps)) for p in ps)
                for s, ps in zip(instance.sessions, paths, strict=True)
            }
            apps = _aimed_apps(instance, position, first_hop)
            for poses, relays in _yaw_choices(instance, grid, stations, names, subset):
                spread = Configuration(poses[0], tuple(relays), apps, everywhere, tuple(poses[1:]))
                if best is not None and _score(instance, spread, gs_cost) >= best:
                    continue
                routes = _best_split(instance, spread, paths, target)
                if routes is None:
                    continue
                configuration = Configuration(
                    poses[0], tuple(relays), apps, routes, tuple(poses[1:])
                )
                report = verify(instance, configuration, target=target, fairness=False)
                if report.feasible:
                    best = _score(instance, configuration, gs_cost)
    return best


CASES = list(range(12))


def _case(index):
    instance = two_gs_instance(index)
    grid = two_gs_grid(instance, index, 3 if index % 2 == 0 or index % 4 == 3 else 2)
    target = 1.0 if index % 4 else 0.8
    gs_cost = 1.5 if index % 3 == 0 else 0.0
    return instance, grid, target, gs_cost


def _check_milp(outcome, expected, target, gs_cost, instance):
    status, objective, configuration, report = outcome
    if expected is None:
        assert status == "infeasible"
        return
    assert status == "optimal"
    assert report.feasible and report.lam >= target - 1e-6, report.reasons
    assert objective == pytest.approx(expected, abs=1e-6)
    assert _score(instance, configuration, gs_cost) == pytest.approx(expected, abs=1e-6)


@pytest.mark.parametrize("index", CASES)
def test_multi_sink_milp_equals_enumeration(index, milp_on_grid):
    """Non-splittable: the MILP's least relays (+ GS cost) equal the enumeration's."""
    instance, grid, target, gs_cost = _case(index)
    expected = brute_force_unsplit(instance, grid, target, gs_cost)
    outcome = milp_on_grid(instance, grid, target, relay_limit=LIMIT, gs_cost=gs_cost)
    _check_milp(outcome, expected, target, gs_cost, instance)


@pytest.mark.parametrize("index", CASES)
def test_multi_sink_splittable_milp_equals_enumeration(index, milp_on_grid):
    """Splittable: the MILP's least relays (+ GS cost) equal the enumeration's (LP per choice)."""
    instance, grid, target, gs_cost = _case(index)
    expected = brute_force_split(instance, grid, target, gs_cost)
    outcome = milp_on_grid(
        instance, grid, target, splittable=True, relay_limit=LIMIT, gs_cost=gs_cost
    )
    _check_milp(outcome, expected, target, gs_cost, instance)


def test_cases_exercise_both_stations_and_splits(milp_on_grid):
    """The cases are not trivial: optima use the second GS, need relays, split over both GSs."""
    uses_second = needs_relays = splits_over_both = 0
    for index in CASES:
        instance, grid, target, gs_cost = _case(index)
        unsplit = milp_on_grid(instance, grid, target, relay_limit=LIMIT, gs_cost=gs_cost)[2]
        if unsplit is not None:
            uses_second += "G2" in {g.id for g in unsplit.ground_stations}
            needs_relays += unsplit.relay_count > 0
        split = milp_on_grid(
            instance, grid, target, splittable=True, relay_limit=LIMIT, gs_cost=gs_cost
        )[2]
        if split is not None:
            ends = {share.path[-1] for shares in split.routes.values() for share in shares}
            splits_over_both += ends == {"GS", "G2"} and unsplit is None
    assert uses_second >= 3 and needs_relays >= 3 and splits_over_both >= 2, (
        uses_second,
        needs_relays,
        splits_over_both,
    )
