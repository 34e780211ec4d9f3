"""Link tables of the DCR MILP (DESIGN §3, formulations/tables.py).

Every check recomputes what the tables should hold from the geometry and the capacity
coefficients (capacities, serving radios, the capacity filter, arcs and hop bounds by a
breadth-first search written here) on small grids, so the file runs in a few seconds.
"""

from __future__ import annotations

import itertools
import math
from collections import deque

import numpy as np
import pytest

from skyhaul_opt.formulations.grid import Discretization, GridParameters, discretize, uniform_yaws
from skyhaul_opt.formulations.kinds import APP, GS, SITE
from skyhaul_opt.formulations.tables import build_tables
from skyhaul_opt.formulations.yaw_dominance import dominated_yaws
from skyhaul_opt.geometry import serving_radio
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.instance.model import RadioLayout
from skyhaul_opt.margins import CAPACITY_MARGIN_MBPS, SECTOR_MARGIN_RAD

COARSE = GridParameters(
    ring_step_m=70.0, angle_step_deg=30.0, segment_step_m=70.0, corridor_m=90.0, yaw_count=3
)
TARGETS = [1.0, 0.6, None]


def _instance(name, apps, gs, relays, safety=10.0):
    """An instance from ``(id, x, y, demand, direction)`` tuples."""
    document = {
        "name": name,
        "radio_profile": "wap60g-paper",
        "ground_station": gs,
        "relays": relays,
        "applications": [
            {"id": i, "x": x, "y": y, "demand_mbps": d, "direction": direction}
            for i, x, y, d, direction in apps
        ],
        "flight": {"safety_distance_m": safety},
    }
    return instance_from_document(document, source=f"{name}.json")


@pytest.fixture(scope="module")
def cases(paper_instances, make_tiny_instance, make_tiny_grid):
    """Small (instance, grid) pairs covering 2/3/irregular radios, unlimited GS, both ways."""
    found = {
        "exp1-far": (paper_instances["exp1-far"], None),
        "exp3-before": (paper_instances["exp3-before"], None),
    }
    three = _instance(
        "three-unlimited",
        [("A0", 300.0, 40.0, 200.0, "both"), ("A1", -150.0, 250.0, 350.0, "upstream")],
        {"radios": "unlimited"},
        {"radios": 3},
    )
    irregular = _instance(
        "irregular",
        [("A0", 60.0, 330.0, 250.0, "downstream"), ("A1", 280.0, -90.0, 420.0, "upstream")],
        {"radios": 3},
        {"radios": 2, "offsets_deg": [0, 90]},
        safety=40.0,
    )
    found["three-unlimited"] = (three, None)
    found["irregular"] = (irregular, None)
    rng = np.random.default_rng(7)
    for index in (0, 3, 4):
        instance = make_tiny_instance(rng, index)
        found[f"tiny-{index}"] = (instance, make_tiny_grid(instance, rng, 8, 3))
    return {
        name: (instance, grid if grid is not None else discretize(instance, COARSE))
        for name, (instance, grid) in found.items()
    }


_CACHE = {}


@pytest.fixture(scope="module")
def tables_of(cases):
    """``tables_of(name, target, relay_limit)``: cached build_tables results."""

    def get(name, target=1.0, relay_limit=None):
        """Tables of case ``name``, built once."""
        key = (name, target, relay_limit)
        if key not in _CACHE:
            instance, grid = cases[name]
            _CACHE[key] = build_tables(instance, grid, target, relay_limit)
        return _CACHE[key]

    return get


CASE_NAMES = [
    "exp1-far",
    "exp3-before",
    "three-unlimited",
    "irregular",
    "tiny-0",
    "tiny-3",
    "tiny-4",
]


# --------------------------------------------------------------------------- helpers


def _reach(profile):
    """Aligned range at the threshold, solving ``f + d D + a D^2 = threshold``."""
    p = profile
    if p.a == 0:
        return (p.threshold - p.f) / p.d
    return (-p.d - math.sqrt(p.d * p.d - 4 * p.a * (p.f - p.threshold))) / (2 * p.a)


def _capacity(profile, dist, alpha_u, alpha_v):
    """DESIGN §2 by hand: angular terms once per end (degrees), threshold, then the cap."""
    p = profile
    u, v = np.abs(np.degrees(alpha_u)), np.abs(np.degrees(alpha_v))
    raw = p.f + p.d * dist + p.a * dist * dist
    raw = raw + p.b * (u * u + v * v) + (p.c * dist + p.e) * (u + v)
    return np.where(raw >= p.threshold, np.minimum(raw, p.cap), 0.0)


def _clear_of_boundaries(beta, yaw, offsets):
    """Half the gap between the two nearest boresights' angles: the distance to a boundary."""
    gaps = sorted(abs(math.remainder(beta - yaw - o, 2 * math.pi)) for o in offsets)
    return math.pi - gaps[0] if len(gaps) == 1 else 0.5 * (gaps[1] - gaps[0])


def _off_edges(profile, dist, alpha_u, alpha_v, clear_u, clear_v):
    """The margin rule of the tables (half margins, as the checks of skyhaul_opt.margins)."""
    u, v = abs(math.degrees(alpha_u)), abs(math.degrees(alpha_v))
    p = profile
    raw = (
        p.f + p.d * dist + p.a * dist * dist + p.b * (u * u + v * v) + (p.c * dist + p.e) * (u + v)
    )
    half = 0.5 * SECTOR_MARGIN_RAD
    return clear_u >= half and clear_v >= half and raw >= p.threshold + 0.5 * CAPACITY_MARGIN_MBPS


def _layout(instance, kind):
    """Radio layout of a node kind (None for applications: they aim at their neighbour)."""
    if kind == GS:
        return instance.ground_station
    if kind == SITE:
        return instance.relay_radios
    return None


def _end(tables, combo, end, yaw_var):
    """Serving radio (or -1) and off-boresight angle at one end of one combo."""
    ends = tables.link_ends[tables.combo_link[combo]]
    node, other = ends[end], ends[1 - end]
    layout = _layout(tables.instance, tables.kind[node])
    if layout is None or layout.unlimited:
        return -1, 0.0
    delta = tables.positions[other] - tables.positions[node]
    radio, alpha = serving_radio(
        math.atan2(delta[1], delta[0]), tables.yaw_value[yaw_var], layout.offsets_array
    )
    return int(radio), float(alpha)


def _end_arrays(tables, end):
    """Vectorized :func:`_end` for every combo: node, radio (-1 none), alpha."""
    ends = tables.link_ends[tables.combo_link]
    node, other = ends[:, end], ends[:, 1 - end]
    yaw_var = tables.combo_yaw_i if end == 0 else tables.combo_yaw_j
    delta = tables.positions[other] - tables.positions[node]
    bearing = np.arctan2(delta[:, 1], delta[:, 0])
    radio = np.full(len(node), -1)
    alpha = np.zeros(len(node))
    for kind in (GS, SITE):
        layout = _layout(tables.instance, kind)
        if layout.unlimited:
            continue
        mask = tables.kind[node] == kind
        r, a = serving_radio(bearing[mask], tables.yaw_value[yaw_var[mask]], layout.offsets_array)
        radio[mask], alpha[mask] = r, a
    return node, yaw_var, radio, alpha


def _session_ends(tables, s):
    """Source and sink nodes of session ``s``."""
    session = tables.sessions[s]
    app = 1 + [a.id for a in tables.instance.applications].index(session.app)
    return (app, 0) if session.direction == "upstream" else (0, app)


def _bfs(adjacency, start):
    """Hop distances from ``start`` over a dict of successor sets."""
    dist = {start: 0}
    queue = deque([start])
    while queue:
        node = queue.popleft()
        for nxt in adjacency.get(node, ()):
            if nxt not in dist:
                dist[nxt] = dist[node] + 1
                queue.append(nxt)
    return dist


def _hop_bounds(arcs, source, sink):
    """Per arc ``(tail, head)``: hops of the shortest source-sink walk through it (inf: none)."""
    forward, backward = {}, {}
    for tail, head in arcs:
        forward.setdefault(tail, set()).add(head)
        backward.setdefault(head, set()).add(tail)
    from_source, to_sink = _bfs(forward, source), _bfs(backward, sink)
    return {(t, h): from_source.get(t, math.inf) + 1 + to_sink.get(h, math.inf) for t, h in arcs}


def _user_demand(tables, link):
    """The smallest demand of a session that may route over a link."""
    sessions = tables.sessions
    apps = [a.id for a in tables.instance.applications]
    for node in tables.link_ends[link]:
        if tables.kind[node] == APP:
            return min(s.demand for s in sessions if s.app == apps[node - 1])
    return min(s.demand for s in sessions)


# --------------------------------------------------------------------------- nodes and links


@pytest.mark.parametrize("name", CASE_NAMES)
def test_nodes_are_gs_then_apps_then_sites(cases, tables_of, name):
    """Node 0 is the GS at the origin, 1..K the apps in order, then grid.sites in order."""
    instance, grid = cases[name]
    t = tables_of(name)
    k = len(instance.applications)
    assert t.kind[0] == GS and t.positions[0].tolist() == [0.0, 0.0]
    assert (t.kind[1 : k + 1] == APP).all()
    assert np.array_equal(t.positions[1 : k + 1], instance.app_positions)
    assert (t.kind[k + 1 :] == SITE).all()
    assert np.array_equal(t.positions[k + 1 :], grid.sites)
    assert t.site_of[: k + 1].tolist() == [-1] * (k + 1)
    assert t.site_of[k + 1 :].tolist() == list(range(len(grid.sites)))
    assert np.array_equal(t.site_nodes, np.arange(k + 1, k + 1 + len(grid.sites)))


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("name", CASE_NAMES)
def test_links_are_in_range_and_never_between_applications(cases, tables_of, name, target):
    """Links are distinct i<j pairs, never app-app, length = distance <= aligned range."""
    t = tables_of(name, target)
    reach = _reach(t.instance.profile)
    assert reach == pytest.approx(float(t.instance.profile.max_range(t.instance.profile.threshold)))
    i, j = t.link_ends[:, 0], t.link_ends[:, 1]
    assert len(t.link_ends) > 0
    assert (i < j).all()
    assert len({(a, b) for a, b in t.link_ends.tolist()}) == len(t.link_ends)
    assert not ((t.kind[i] == APP) & (t.kind[j] == APP)).any()
    length = np.hypot(*(t.positions[j] - t.positions[i]).T)
    assert np.allclose(t.link_length, length, rtol=0, atol=1e-9)
    assert (t.link_length <= reach + 1e-9).all()
    assert (t.link_length > 0).all()
    sites = (t.kind[i] == SITE) & (t.kind[j] == SITE)
    assert (t.link_length[sites] >= t.instance.flight.safety_distance).all()
    # every link has a combo, every combo a valid link
    assert set(np.unique(t.combo_link).tolist()) == set(range(len(t.link_ends)))


@pytest.mark.parametrize("name", CASE_NAMES)
def test_conflicts_are_the_close_pairs_of_kept_sites(tables_of, name):
    """conflicts lists exactly the pairs of kept sites closer than the safety distance."""
    t = tables_of(name, None)
    kept = sorted(set(t.link_ends.ravel().tolist()) & set(t.site_nodes.tolist()))
    safety = t.instance.flight.safety_distance
    expected = {
        (a, b)
        for a, b in itertools.combinations(kept, 2)
        if math.dist(t.positions[a], t.positions[b]) < safety
    }
    assert {tuple(sorted(c)) for c in t.conflicts.tolist()} == expected


# --------------------------------------------------------------------------- combos


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("name", CASE_NAMES)
def test_combo_capacity_is_the_model_at_the_geometry(tables_of, name, target):
    """Each combo's capacity is Cap(distance, alpha_i, alpha_j) from serving_radio at its yaws."""
    t = tables_of(name, target)
    alphas = []
    for end in (0, 1):
        node, yaw_var, _, alpha = _end_arrays(t, end)
        no_yaw = (t.kind[node] == APP) | (
            (t.kind[node] == GS) & t.instance.ground_station.unlimited
        )
        assert (yaw_var[no_yaw] == -1).all()
        assert (yaw_var[~no_yaw] >= 0).all()
        assert np.array_equal(t.yaw_node[yaw_var[~no_yaw]], node[~no_yaw])
        alphas.append(alpha)
    dist = np.hypot(
        *(t.positions[t.link_ends[t.combo_link, 1]] - t.positions[t.link_ends[t.combo_link, 0]]).T
    )
    expected = _capacity(t.instance.profile, dist, alphas[0], alphas[1])
    assert np.allclose(t.combo_capacity, expected, rtol=0, atol=1e-9)
    assert np.allclose(
        t.combo_capacity, t.instance.profile.capacity(dist, *alphas), rtol=0, atol=1e-9
    )
    # spot-check the vectorized recomputation with the scalar one on a few combos
    for combo in range(0, len(t.combo_link), max(1, len(t.combo_link) // 25)):
        _, a_i = _end(t, combo, 0, t.combo_yaw_i[combo])
        _, a_j = _end(t, combo, 1, t.combo_yaw_j[combo])
        value = float(t.instance.profile.capacity(dist[combo], a_i, a_j))
        assert t.combo_capacity[combo] == pytest.approx(value, abs=1e-9)


@pytest.mark.parametrize("target", [1.0, 0.6])
@pytest.mark.parametrize("name", CASE_NAMES)
def test_capacity_filter_keeps_combos_that_carry_the_smallest_user(tables_of, name, target):
    """With a fixed lambda every combo carries target * the smallest demand that may use it."""
    t = tables_of(name, target)
    need = np.array([target * _user_demand(t, link) for link in range(len(t.link_ends))])
    assert (t.combo_capacity >= need[t.combo_link] * (1 - 1e-12)).all()
    assert (t.combo_capacity > 0).all()


def _enumerated_combos(t, need_of_link):
    """Every (link, yaw_i, yaw_j) over the tables' yaw sets that passes the capacity filter.

    Combos on an edge (a neighbour within the sector margin of a boundary, or a raw capacity
    within the capacity margin of the threshold) are not offered (skyhaul_opt.margins).
    """
    yaws = {n: np.flatnonzero(t.yaw_node == n).tolist() for n in np.unique(t.yaw_node)}
    profile = t.instance.profile
    found = set()
    nodes = set(t.link_ends.ravel().tolist())
    safety = t.instance.flight.safety_distance
    reach = _reach(profile)
    candidates = [
        (a, b)
        for a, b in itertools.combinations(sorted(nodes), 2)
        if not (t.kind[a] == APP and t.kind[b] == APP)
        and math.dist(t.positions[a], t.positions[b]) <= reach
        and not (
            t.kind[a] == SITE
            and t.kind[b] == SITE
            and math.dist(t.positions[a], t.positions[b]) < safety
        )
    ]
    for a, b in candidates:
        dist = math.dist(t.positions[a], t.positions[b])
        ends = []
        for node, other in ((a, b), (b, a)):
            layout = _layout(t.instance, t.kind[node])
            if layout is None or layout.unlimited:
                ends.append([(-1, 0.0, math.inf)])
                continue
            delta = t.positions[other] - t.positions[node]
            beta = math.atan2(delta[1], delta[0])
            options = []
            for var in yaws.get(node, []):
                yaw = t.yaw_value[var]
                _, alpha = serving_radio(beta, yaw, layout.offsets_array)
                clear = _clear_of_boundaries(beta, yaw, layout.offsets_array)
                options.append((var, float(alpha), clear))
            ends.append(options)
        need = need_of_link(a, b)
        for (vi, ai, ci), (vj, aj, cj) in itertools.product(*ends):
            cap = float(_capacity(profile, dist, ai, aj))
            off_edges = _off_edges(profile, dist, ai, aj, ci, cj)
            if off_edges and cap > 0 and cap >= need * (1 - 1e-12):
                found.add((a, b, vi, vj))
    return found


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("name", CASE_NAMES)
def test_combos_are_exactly_the_yaw_pairs_that_pass_the_filter(tables_of, name, target):
    """Among kept nodes and yaws, the combos are all and only the pairs passing the filter."""
    t = tables_of(name, target)
    apps = [a.id for a in t.instance.applications]
    smallest = min(s.demand for s in t.sessions)

    def need_of_link(a, b):
        """target * the smallest demand that may use link (a, b); 0 for the budget variant."""
        if target is None:
            return 0.0
        for node in (a, b):
            if t.kind[node] == APP:
                return target * min(s.demand for s in t.sessions if s.app == apps[node - 1])
        return target * smallest

    ends = t.link_ends[t.combo_link]
    stored = {
        (int(a), int(b), int(yi), int(yj))
        for (a, b), yi, yj in zip(ends, t.combo_yaw_i, t.combo_yaw_j, strict=True)
    }
    assert len(stored) == len(t.combo_link)  # no duplicate combo
    assert stored == _enumerated_combos(t, need_of_link)


@pytest.mark.parametrize("name", CASE_NAMES)
def test_budget_variant_keeps_every_positive_capacity_combo(tables_of, name):
    """target=None drops only zero-capacity combos: small ones stay, a superset of lambda=1."""
    free = tables_of(name, None)
    fixed = tables_of(name, 1.0)
    assert (free.combo_capacity > 0).all()
    smallest = min(s.demand for s in free.sessions)
    assert (free.combo_capacity < smallest).any()  # combos too weak for lambda = 1 are kept

    def keyed(t):
        """Combos as (node_i, node_j, yaw_i, yaw_j) with yaw values, comparable across tables."""
        return {
            (
                int(t.link_ends[t.combo_link[c], 0]),
                int(t.link_ends[t.combo_link[c], 1]),
                None if t.combo_yaw_i[c] < 0 else float(t.yaw_value[t.combo_yaw_i[c]]),
                None if t.combo_yaw_j[c] < 0 else float(t.yaw_value[t.combo_yaw_j[c]]),
            )
            for c in range(len(t.combo_link))
        }

    assert keyed(fixed) <= keyed(free)
    assert len(free.combo_link) > len(fixed.combo_link)


# --------------------------------------------------------------------------- radios


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("name", CASE_NAMES)
def test_radio_groups_follow_the_serving_radio(tables_of, name, target):
    """Group = (node, yaw, serving radio); an app is one group; an unlimited GS one per link."""
    t = tables_of(name, target)
    key_of_group = {}
    group_of_key = {}
    for end in (0, 1):
        node, yaw_var, radio, _ = _end_arrays(t, end)
        groups = t.combo_radio_i if end == 0 else t.combo_radio_j
        assert np.array_equal(t.radio_node[groups], node)
        assert np.array_equal(t.radio_yaw[groups], yaw_var)
        for c in range(len(node)):
            n = int(node[c])
            if t.kind[n] == APP:
                key = ("app", n)
            elif t.kind[n] == GS and t.instance.ground_station.unlimited:
                key = ("dedicated", int(t.combo_link[c]))
            else:
                key = ("radio", n, int(yaw_var[c]), int(radio[c]))
            group = int(groups[c])
            assert key_of_group.setdefault(group, key) == key
            assert group_of_key.setdefault(key, group) == group
    assert set(key_of_group) == set(range(len(t.radio_node)))  # every group is used


def test_a_shared_radio_groups_both_neighbours():
    """Two neighbours served by one radio at one yaw share the group; the other radio doesn't."""
    instance = _instance(
        "shared",
        [("A0", 0.0, 150.0, 300.0, "upstream"), ("A1", 31.0, 147.0, 300.0, "upstream")],
        {"radios": 2, "offsets_deg": [0, 180]},
        {"radios": 2, "offsets_deg": [0, 180]},
    )
    grid = discretize(instance, GridParameters(ring_step_m=500.0, segment_step_m=0.0))
    assert len(grid.sites) == 0  # GS and the two apps only
    t = build_tables(instance, grid, 1.0)
    # per GS yaw, the two GS-app links are both served by the radio nearest ~84-90 deg
    for var in np.flatnonzero(t.yaw_node == 0):
        at_yaw = np.flatnonzero(t.combo_yaw_i == var)
        assert sorted(t.link_ends[t.combo_link[at_yaw], 1].tolist()) == [1, 2]
        assert len(set(t.combo_radio_i[at_yaw].tolist())) == 1
    # different yaws are different groups
    assert len(set(t.combo_radio_i.tolist())) == int(np.sum(t.yaw_node == 0))


# --------------------------------------------------------------------------- arcs


def _expected_arcs(t, s, target, relay_limit):
    """Directed links that carry session ``s`` and lie on a short enough source-sink walk."""
    source, sink = _session_ends(t, s)
    demand = t.sessions[s].demand
    best = np.zeros(len(t.link_ends))
    np.maximum.at(best, t.combo_link, t.combo_capacity)
    candidates = []
    for link, (a, b) in enumerate(t.link_ends.tolist()):
        carries = best[link] > 0 if target is None else best[link] >= target * demand * (1 - 1e-12)
        if not carries:
            continue
        for tail, head in ((a, b), (b, a)):
            if (tail == source or t.kind[tail] == SITE) and (head == sink or t.kind[head] == SITE):
                candidates.append((tail, head))
    limit = math.inf if relay_limit is None else relay_limit + 1
    hops = _hop_bounds(candidates, source, sink)
    return {arc for arc in candidates if math.isfinite(hops[arc]) and hops[arc] <= limit}


@pytest.mark.parametrize("relay_limit", [None, 0, 1, 2])
@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("name", CASE_NAMES)
def test_arcs_run_from_source_to_sink_on_short_paths(tables_of, name, target, relay_limit):
    """Arcs leave the source or a site, enter a site or the sink, and lie on a path <= L+1 hops."""
    t = tables_of(name, target, relay_limit)
    limit = math.inf if relay_limit is None else relay_limit + 1
    for s in range(len(t.sessions)):
        source, sink = _session_ends(t, s)
        mine = t.arc_session == s
        tails, heads, links = t.arc_tail[mine], t.arc_head[mine], t.arc_link[mine]
        arcs = list(zip(tails.tolist(), heads.tolist(), strict=True))
        assert len(set(arcs)) == len(arcs)
        for (tail, head), link in zip(arcs, links.tolist(), strict=True):
            assert sorted((tail, head)) == t.link_ends[link].tolist()
            assert head != source and tail != sink
            assert tail == source or t.kind[tail] == SITE
            assert head == sink or t.kind[head] == SITE
        hops = _hop_bounds(arcs, source, sink)
        assert all(math.isfinite(h) and h <= limit for h in hops.values()), (s, hops)
        assert set(arcs) == _expected_arcs(t, s, target, relay_limit)


@pytest.mark.parametrize("name", CASE_NAMES)
def test_relay_limit_zero_leaves_direct_links_only(tables_of, name):
    """With relay_limit=0 only source->sink arcs remain, and no site is kept."""
    t = tables_of(name, 1.0, 0)
    for s in range(len(t.sessions)):
        source, sink = _session_ends(t, s)
        mine = t.arc_session == s
        assert (t.arc_tail[mine] == source).all() and (t.arc_head[mine] == sink).all()
    assert not np.isin(t.site_nodes, t.link_ends).any()
    assert t.reductions["sites_kept"] == 0


def test_arcs_on_no_path_are_dropped_without_a_relay_limit():
    """Sites that reach the GS but not the app carry no arc, with a hop limit or without."""
    instance = _instance(
        "far",
        [("A", 1300.0, 0.0, 150.0, "upstream")],
        {"radios": 2},
        {"radios": 2},
    )
    sites = np.array([[100.0, 0.0], [200.0, 0.0], [300.0, 0.0]])
    grid = Discretization(
        sites=sites,
        seeded=np.zeros(3, dtype=bool),
        gs_yaws=uniform_yaws(instance.ground_station, 3),
        site_yaws=[uniform_yaws(instance.relay_radios, 3) for _ in sites],
        parameters=GridParameters(),
    )
    assert len(build_tables(instance, grid, 1.0, relay_limit=10).arc_session) == 0
    assert len(build_tables(instance, grid, 1.0, relay_limit=None).arc_session) == 0


@pytest.mark.parametrize("relay_limit", [None, 1, 2])
@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("name", CASE_NAMES)
def test_every_kept_site_has_two_links_and_an_arc(tables_of, name, target, relay_limit):
    """Sites in the tables have >= 2 links, lie on some arc, and sites_kept counts them."""
    t = tables_of(name, target, relay_limit)
    degree = np.bincount(t.link_ends.ravel(), minlength=len(t.kind))
    kept = t.site_nodes[degree[t.site_nodes] > 0]
    assert (degree[kept] >= 2).all()
    on_arcs = set(t.arc_tail.tolist()) | set(t.arc_head.tolist())
    assert set(kept.tolist()) <= on_arcs
    assert t.reductions["sites_kept"] == len(kept)
    # yaw variables exist only for the GS (finite radios) and kept sites
    assert set(t.yaw_node.tolist()) - {0} == set(kept.tolist())


# --------------------------------------------------------------------------- dominated yaws

BACK_TO_BACK = RadioLayout((0.0, math.pi))


def test_dominated_yaws_by_hand():
    """Radios 0/180, neighbours at 10 and 200 deg: yaw 5 beats 0 and 90; 180 differs by radio."""
    bearings = np.radians([10.0, 200.0])
    yaws = np.radians([0.0, 5.0, 90.0, 180.0])
    radio, alpha = serving_radio(bearings[None, :], yaws[:, None], BACK_TO_BACK.offsets_array)
    # yaw 0: radio 0 at 10 deg, radio 1 at 20 deg; yaw 5: 5 and 15 deg (same radios);
    # yaw 90: radio 0 at -80, radio 1 at -70 (same radios, worse); yaw 180: radios swapped.
    assert radio.tolist() == [[0, 1], [0, 1], [0, 1], [1, 0]]
    assert np.allclose(np.abs(np.degrees(alpha)), [[10, 20], [5, 15], [80, 70], [10, 20]])
    assert dominated_yaws(BACK_TO_BACK, bearings, yaws).tolist() == [True, False, True, False]
    # without yaw 5, yaw 0 dominates 90 and nothing dominates 0
    assert dominated_yaws(BACK_TO_BACK, bearings, yaws[[0, 2, 3]]).tolist() == [
        False,
        True,
        False,
    ]
    # equal yaws: the first listed survives
    assert dominated_yaws(BACK_TO_BACK, bearings, np.radians([5.0, 5.0])).tolist() == [
        False,
        True,
    ]


@pytest.mark.parametrize(
    "layout",
    [BACK_TO_BACK, RadioLayout.equally_spaced(3), RadioLayout((0.0, math.pi / 2))],
    ids=["back-to-back", "three", "irregular"],
)
def test_a_dominated_yaw_never_serves_a_neighbour_better(layout, profile):
    """For random nodes, each dominated yaw has an undominated one that is as good everywhere."""
    rng = np.random.default_rng(11)
    dists = np.array([20.0, 80.0, 150.0, 280.0, 390.0])
    others = np.radians([0.0, 7.0, 33.0])
    seen = 0
    for _ in range(300):
        bearings = rng.uniform(-math.pi, math.pi, rng.integers(1, 5))
        yaws = rng.uniform(0, layout.period, rng.integers(2, 8))
        dominated = dominated_yaws(layout, bearings, yaws)
        assert not dominated.all()
        radio, alpha = serving_radio(bearings[None, :], yaws[:, None], layout.offsets_array)
        cap = profile.capacity(
            dists[None, None, :, None], alpha[:, :, None, None], others[None, None, None, :]
        )
        for o in np.flatnonzero(dominated):
            seen += 1
            assert any(
                (radio[q] == radio[o]).all() and (cap[q] >= cap[o] - 1e-9).all()
                for q in np.flatnonzero(~dominated)
            )
    assert seen > 50


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("name", CASE_NAMES)
def test_tables_keep_no_dominated_yaw(tables_of, name, target):
    """After the reduction, no yaw of a node is dominated given that node's linked neighbours."""
    t = tables_of(name, target)
    for node in np.unique(t.yaw_node):
        variables = np.flatnonzero(t.yaw_node == node)
        linked = t.link_ends[(t.link_ends == node).any(axis=1)]
        other = np.where(linked[:, 0] == node, linked[:, 1], linked[:, 0])
        if len(variables) < 2 or len(other) == 0:
            continue
        delta = t.positions[other] - t.positions[node]
        layout = _layout(t.instance, t.kind[node])
        bearings = np.arctan2(delta[:, 1], delta[:, 0])
        assert not dominated_yaws(layout, bearings, t.yaw_value[variables]).any()


def test_the_dominance_reduction_fires(tables_of):
    """Some case drops yaws as dominated, so the previous test is not vacuous."""
    assert sum(tables_of(name, 1.0).reductions["yaws_dominated"] for name in CASE_NAMES) > 0


# --------------------------------------------------------------------------- sizes


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("name", CASE_NAMES)
def test_sizes_match_the_arrays(tables_of, name, target):
    """sizes() counts equal the lengths of the arrays they describe."""
    t = tables_of(name, target)
    assert t.sizes() == {
        "sites": len(t.site_nodes),
        "links": len(t.link_ends),
        "yaw_pairs": len(t.combo_link),
        "arcs": len(t.arc_session),
        "yaw_variables": len(t.yaw_node),
        "radio_groups": len(t.radio_node),
        "conflicts": len(t.conflicts),
    }
    assert len(t.link_length) == len(t.link_ends)
    for name_ in ("combo_yaw_i", "combo_yaw_j", "combo_capacity", "combo_radio_i", "combo_radio_j"):
        assert len(getattr(t, name_)) == len(t.combo_link)
    assert len(t.yaw_value) == len(t.yaw_node) and len(t.radio_yaw) == len(t.radio_node)
    for name_ in ("arc_link", "arc_tail", "arc_head"):
        assert len(getattr(t, name_)) == len(t.arc_session)
