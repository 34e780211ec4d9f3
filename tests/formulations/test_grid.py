"""Candidate sites and yaw sets of the discretized DCR MILP (DESIGN §3, formulations/grid.py).

Expected values are recomputed here from the documented generator (polar rings, square
lattice, segment points, corridor, safety distance, link range, seeds, uniform yaws), not
taken from the package.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from skyhaul_opt.configuration import Configuration, NodePose
from skyhaul_opt.errors import InputError
from skyhaul_opt.formulations.grid import (
    GridParameters,
    discretize,
    distance_to_segments,
    uniform_yaws,
)
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.instance.model import RadioLayout

TOL = 1e-9


def _instance(apps, gs=None, relays=None, safety=10.0, demand=300.0):
    """An instance with applications at the given ``(x, y)`` positions."""
    document = {
        "name": "grid-test",
        "radio_profile": "wap60g-paper",
        "ground_station": gs if gs is not None else {"radios": 2, "offsets_deg": [0, 180]},
        "relays": relays if relays is not None else {"radios": 2, "offsets_deg": [0, 180]},
        "applications": [
            {"id": f"A{k}", "x": float(x), "y": float(y), "demand_mbps": demand}
            for k, (x, y) in enumerate(apps)
        ],
        "flight": {"safety_distance_m": safety},
    }
    return instance_from_document(document, source="grid-test.json")


def _reach(instance):
    """Aligned range at the threshold, from the quadratic ``f + d D + a D^2 = threshold``."""
    p = instance.profile
    if p.a == 0:
        return (p.threshold - p.f) / p.d
    return (-p.d - math.sqrt(p.d * p.d - 4 * p.a * (p.f - p.threshold))) / (2 * p.a)


def _segment_distance(point, app):
    """Distance from a point to the segment GS(origin)-app, in plain Python."""
    (px, py), (ax, ay) = point, app
    t = max(0.0, min(1.0, (px * ax + py * ay) / (ax * ax + ay * ay)))
    return math.hypot(px - t * ax, py - t * ay)


def _kept_by_filters(points, instance, corridor=None):
    """The documented filters: corridor, and the safety distance to the GS and the apps."""
    apps = [tuple(p) for p in instance.app_positions]
    others = [(0.0, 0.0), *apps]
    safety = instance.flight.safety_distance
    kept = []
    for x, y in points:
        if corridor is not None and min(_segment_distance((x, y), a) for a in apps) > corridor:
            continue
        gaps = [math.hypot(x - ox, y - oy) for ox, oy in others]
        if min(gaps) >= safety:
            kept.append((x, y))
    return kept


def _same_point_sets(actual, expected, tol=1e-7):
    """Whether two point lists are the same set, point by point within ``tol``."""
    actual = np.asarray(actual, dtype=float).reshape(-1, 2)
    expected = np.asarray(expected, dtype=float).reshape(-1, 2)
    if len(actual) != len(expected):
        return False
    gaps = np.hypot(*(actual[:, None, :] - expected[None, :, :]).transpose(2, 0, 1))
    return bool((gaps.min(axis=1) <= tol).all() and (gaps.min(axis=0) <= tol).all())


def _circular_member(value, values, period, tol=1e-12):
    """Whether ``value`` equals one of ``values`` modulo ``period``."""
    gaps = np.mod(np.asarray(values) - value, period)
    return bool(np.any(np.minimum(gaps, period - gaps) <= tol))


@pytest.fixture(scope="module")
def far(paper_instances):
    """exp1-far: two applications 360 m out at 90 and 78 deg, back-to-back radios."""
    return paper_instances["exp1-far"]


# --------------------------------------------------------------------------- polar / square


def test_polar_points_lie_on_rings_and_angle_multiples(far):
    """Polar sites sit at ring_step multiples and angle_step multiples, out to max r + 1 ring."""
    params = GridParameters(
        ring_step_m=70.0, angle_step_deg=25.0, segment_step_m=0.0, corridor_m=None, yaw_count=2
    )
    grid = discretize(far, params)
    assert len(grid.sites) > 0
    assert not grid.seeded.any()
    radius = np.hypot(grid.sites[:, 0], grid.sites[:, 1])
    rings = radius / params.ring_step_m
    assert np.allclose(rings, np.round(rings), atol=TOL)
    assert (np.round(rings) >= 1).all()
    farthest = max(a.radius for a in far.applications)
    assert radius.max() <= farthest + params.ring_step_m + TOL
    angles = np.mod(np.degrees(np.arctan2(grid.sites[:, 1], grid.sites[:, 0])), 360.0)
    steps = angles / params.angle_step_deg
    # 360 is not a multiple of 25: 0 and 350 are neighbours, 375 never appears
    assert np.allclose(steps, np.round(steps), atol=1e-7)
    assert np.round(steps).max() <= 14


def test_polar_grid_is_the_whole_filtered_lattice(far):
    """Every ring/angle lattice point that passes safety and range filters is a site, no other."""
    params = GridParameters(
        ring_step_m=70.0, angle_step_deg=25.0, segment_step_m=0.0, corridor_m=None, yaw_count=2
    )
    farthest = max(a.radius for a in far.applications)
    lattice = [
        (k * 70.0 * math.cos(math.radians(j * 25.0)), k * 70.0 * math.sin(math.radians(j * 25.0)))
        for k in range(1, int((farthest + 70.0) // 70.0) + 1)
        for j in range(15)  # 0, 25, ..., 350 deg
    ]
    expected = _kept_by_filters(lattice, far)
    grid = discretize(far, params)
    assert _same_point_sets(grid.sites, expected)


def test_square_grid_points_lie_on_a_square_lattice(far):
    """The square option gives points on one lattice of spacing square_step_m, within radius."""
    step = 80.0
    params = GridParameters(
        kind="square", square_step_m=step, segment_step_m=0.0, corridor_m=None, yaw_count=2
    )
    grid = discretize(far, params)
    assert len(grid.sites) > 0
    origin = grid.sites.min(axis=0)
    cells = (grid.sites - origin) / step
    assert np.allclose(cells, np.round(cells), atol=TOL)
    # both axes use spacing `step` (some pair of sites differs by exactly one step in x and y)
    assert np.any(np.isclose(np.diff(np.unique(grid.sites[:, 0])), step))
    assert np.any(np.isclose(np.diff(np.unique(grid.sites[:, 1])), step))
    farthest = max(a.radius for a in far.applications)
    assert np.hypot(*grid.sites.T).max() <= farthest + params.ring_step_m + TOL
    # and it is the whole filtered lattice through the GS, within the grid's radius
    radius = farthest + params.ring_step_m
    count = math.ceil(radius / step)
    ticks = [k * step for k in range(-count, count + 1)]
    lattice = [(x, y) for x in ticks for y in ticks if math.hypot(x, y) <= radius + TOL]
    assert _same_point_sets(grid.sites, _kept_by_filters(lattice, far))


def test_square_grid_is_anchored_at_the_ground_station(far):
    """Square-grid coordinates are multiples of square_step_m (the lattice through the GS)."""
    step = 80.0
    params = GridParameters(
        kind="square", square_step_m=step, segment_step_m=0.0, corridor_m=None, yaw_count=2
    )
    cells = discretize(far, params).sites / step
    assert np.allclose(cells, np.round(cells), atol=TOL)


# --------------------------------------------------------------------------- segment points


def test_segment_points_lie_on_gs_app_segments_at_step_multiples():
    """Segment points sit on a GS-app segment at k * segment_step_m (k >= 1), short of the app."""
    apps = [(250.0, 0.0), (-200.0, -150.0), (120.0, 310.0)]
    instance = _instance(apps)
    step = 40.0
    # a single polar ring at 5 km lies outside a 1 m corridor: only segment points remain
    params = GridParameters(
        ring_step_m=5000.0, angle_step_deg=90.0, segment_step_m=step, corridor_m=1.0
    )
    grid = discretize(instance, params)
    assert len(grid.sites) > 0
    for x, y in grid.sites:
        on = []
        for ax, ay in apps:
            length = math.hypot(ax, ay)
            cross = (x * ay - y * ax) / length
            t = (x * ax + y * ay) / length**2
            if abs(cross) <= 1e-7 and 0 < t < 1:
                on.append(t * length)
        assert on, (x, y)
        assert any(abs(d / step - round(d / step)) <= 1e-9 and round(d / step) >= 1 for d in on)
    expected = []
    for ax, ay in apps:
        length = math.hypot(ax, ay)
        k = 1
        while k * step < length - 1e-9:
            expected.append((ax * k * step / length, ay * k * step / length))
            k += 1
    assert _same_point_sets(grid.sites, _kept_by_filters(expected, instance, corridor=1.0))


def test_segment_step_zero_gives_no_segment_points():
    """segment_step_m = 0 turns segment points off (only the polar grid, outside the corridor)."""
    instance = _instance([(250.0, 0.0)])
    params = GridParameters(ring_step_m=5000.0, segment_step_m=0.0, corridor_m=1.0)
    assert len(discretize(instance, params).sites) == 0


# --------------------------------------------------------------------------- filters


def test_corridor_keeps_only_sites_near_some_segment(far):
    """With corridor_m set, every non-seed site is within corridor_m of a GS-app segment."""
    corridor = 60.0
    params = GridParameters(ring_step_m=30.0, angle_step_deg=10.0, corridor_m=corridor)
    grid = discretize(far, params)
    apps = far.app_positions
    near = distance_to_segments(grid.sites, apps)
    assert (near[~grid.seeded] <= corridor + TOL).all()
    for point in grid.sites[~grid.seeded]:
        assert min(_segment_distance(point, a) for a in apps) <= corridor + TOL
    # the filter does act: without it there are points outside the corridor ...
    wide = discretize(far, dataclasses.replace(params, corridor_m=None))
    outside = distance_to_segments(wide.sites, apps) > corridor + TOL
    assert outside.any()
    # ... and the corridor grid is exactly the wide grid restricted to the corridor
    assert _same_point_sets(grid.sites, wide.sites[~outside])


def test_no_site_is_closer_than_the_safety_distance_to_gs_or_apps():
    """Grid and segment points closer than the safety distance to the GS or an app are dropped."""
    apps = [(0.0, 300.0), (150.0, 200.0)]
    safety = 45.0
    params = GridParameters(
        ring_step_m=20.0, angle_step_deg=10.0, segment_step_m=15.0, corridor_m=None
    )
    grid = discretize(_instance(apps, safety=safety), params)
    others = np.vstack([[0.0, 0.0], apps])
    gaps = np.hypot(*(grid.sites[:, None, :] - others[None, :, :]).transpose(2, 0, 1))
    assert (gaps >= safety).all()
    # the same generator with a 10 m safety distance does produce points inside 45 m
    loose = discretize(_instance(apps, safety=10.0), params)
    loose_gaps = np.hypot(*(loose.sites[:, None, :] - others[None, :, :]).transpose(2, 0, 1))
    assert (loose_gaps < safety).any()
    assert (loose_gaps >= 10.0).all()


def test_far_application_stays_connectable_through_the_grid():
    """An app 1300 m out (150 Mbps) is joined to the GS by a chain of in-range grid sites."""
    instance = _instance([(1300.0, 0.0)], demand=150.0)
    reach = _reach(instance)
    # a chain on the segment exists: 5 hops of 260 m each carry 150 Mbps aligned
    assert float(instance.profile.aligned(260.0)) >= 150.0
    grid = discretize(instance, GridParameters(segment_step_m=50.0, corridor_m=50.0))
    nodes = np.vstack([[0.0, 0.0], grid.sites, instance.app_positions])
    seen, frontier = {0}, [0]
    while frontier:
        node = frontier.pop()
        near = np.flatnonzero(np.hypot(*(nodes - nodes[node]).T) <= reach)
        for other in set(near.tolist()) - seen:
            seen.add(other)
            frontier.append(other)
    assert len(nodes) - 1 in seen


def test_distance_to_segments_by_hand():
    """distance_to_segments: perpendicular inside a segment, endpoint distance beyond it."""
    apps = np.array([[100.0, 0.0], [0.0, 50.0]])
    points = np.array(
        [
            [50.0, 7.0],  # above the first segment: 7
            [130.0, 40.0],  # beyond the first app: 50 (3-4-5); second segment: 130
            [-3.0, -4.0],  # behind the GS: 5 to the origin
            [20.0, 20.0],  # 20 from both segments
            [-6.0, 58.0],  # beyond the second app: 10
        ]
    )
    assert np.allclose(distance_to_segments(points, apps), [7.0, 50.0, 5.0, 20.0, 10.0])
    assert np.all(np.isinf(distance_to_segments(points, np.zeros((0, 2)))))


# --------------------------------------------------------------------------- seeds


def _seed(instance, gs_yaw, relays):
    """A seed configuration: relays ``(x, y, yaw)`` named R1, R2, ...; routes via R1."""
    poses = [NodePose(f"R{k + 1}", x, y, yaw) for k, (x, y, yaw) in enumerate(relays)]
    apps = [NodePose(a.id, a.x, a.y, 0.0) for a in instance.applications]
    paths = {s.id: [s.app, "R1", "GS"] for s in instance.sessions}
    return Configuration.with_paths(NodePose("GS", 0.0, 0.0, gs_yaw), poses, apps, paths)


def test_seed_relays_are_added_exactly_with_their_yaws(far):
    """Seed relays are sites with bit-identical coordinates, seeded, and carry their yaws."""
    params = GridParameters(ring_step_m=60.0, angle_step_deg=20.0, corridor_m=80.0, yaw_count=3)
    app = far.applications[0]
    first = _seed(
        far,
        0.3,
        [
            (123.456789, 234.5678901, 1.234),
            (-17.25, 305.125, -2.5),  # negative yaw: reduced modulo the period
            (0.0, -300.0, 0.7),  # outside the corridor: kept anyway
            (app.x + 3.0, app.y, 2.0),  # inside the safety distance of an app: kept anyway
        ],
    )
    second = _seed(far, 4.0, [(123.456789, 234.5678901, 3.0)])  # same site, another yaw
    seeds = [first, second]
    grid = discretize(far, params, seeds)
    plain = discretize(far, params)
    period = far.relay_radios.period
    assert period == pytest.approx(math.pi)
    assert grid.seed_count == 2
    positions = {(r.x, r.y) for s in seeds for r in s.relays}
    assert int(grid.seeded.sum()) == len(positions) == 4
    # grid sites first, then the seed sites
    assert len(grid.sites) == len(plain.sites) + 4
    assert np.array_equal(grid.sites[: len(plain.sites)], plain.sites)
    for seed in seeds:
        for relay in seed.relays:
            match = np.flatnonzero((grid.sites[:, 0] == relay.x) & (grid.sites[:, 1] == relay.y))
            assert len(match) == 1, relay
            site = match[0]
            assert grid.seeded[site]
            yaws = grid.site_yaws[site]
            assert _circular_member(relay.yaw, yaws, period)
            assert (yaws >= 0).all() and (yaws < period).all()
            # the uniform yaws are still there
            assert all(_circular_member(y, yaws, period) for y in uniform_yaws(far.relay_radios, 3))
    shared = np.flatnonzero((grid.sites[:, 0] == 123.456789) & (grid.sites[:, 1] == 234.5678901))
    assert len(grid.site_yaws[shared[0]]) == 3 + 2
    gs_period = far.ground_station.period
    for seed in seeds:
        assert _circular_member(seed.ground_station.yaw, grid.gs_yaws, gs_period)
    assert len(grid.gs_yaws) == 3 + 2
    assert not grid.seeded[: len(plain.sites)].any()


def test_seed_on_a_grid_point_marks_it_seeded_without_a_duplicate(far):
    """A seed relay exactly at a grid point reuses that site (seeded) and adds its yaw."""
    params = GridParameters(ring_step_m=60.0, angle_step_deg=20.0, corridor_m=80.0, yaw_count=3)
    plain = discretize(far, params)
    x, y = plain.sites[5]
    grid = discretize(far, params, [_seed(far, 0.0, [(x, y, 0.5)])])
    assert len(grid.sites) == len(plain.sites)
    assert np.flatnonzero(grid.seeded).tolist() == [5]
    assert _circular_member(NodePose("R", 0, 0, 0.5).yaw, grid.site_yaws[5], math.pi)


def test_seed_next_to_a_grid_point_keeps_its_exact_coordinates(far):
    """A seed relay 3e-7 m from the grid point (60, 0) is still a site at its exact position."""
    params = GridParameters(ring_step_m=60.0, angle_step_deg=20.0, corridor_m=80.0, yaw_count=3)
    plain = discretize(far, params)
    assert plain.sites[0].tolist() == [60.0, 0.0]  # ring 1, angle 0
    relay = (60.0 + 3e-7, 0.0, 0.5)
    grid = discretize(far, params, [_seed(far, 0.0, [relay])])
    hit = (grid.sites[:, 0] == relay[0]) & (grid.sites[:, 1] == relay[1])
    assert hit.any()


# --------------------------------------------------------------------------- yaw sets


@pytest.mark.parametrize(
    ("radios", "period"),
    [
        ({"radios": 2, "offsets_deg": [0, 180]}, math.pi),
        ({"radios": 2}, math.pi),
        ({"radios": 3}, 2 * math.pi / 3),
        ({"radios": 4}, math.pi / 2),
        ({"radios": 2, "offsets_deg": [0, 90]}, 2 * math.pi),
    ],
)
@pytest.mark.parametrize("count", [1, 4, 6])
def test_yaw_sets_are_uniform_over_the_symmetry_period(radios, period, count):
    """GS and sites get yaw_count yaws k * period / yaw_count over the layout's period."""
    instance = _instance([(200.0, 100.0)], gs=radios, relays=radios)
    params = GridParameters(ring_step_m=60.0, angle_step_deg=30.0, yaw_count=count)
    grid = discretize(instance, params)
    expected = np.array([k * period / count for k in range(count)])
    assert instance.relay_radios.period == pytest.approx(period)
    assert len(grid.sites) == len(grid.site_yaws) > 0
    for yaws in grid.site_yaws:
        assert len(yaws) == count
        assert np.allclose(yaws, expected, atol=1e-12)
    assert np.allclose(grid.gs_yaws, expected, atol=1e-12)
    assert np.allclose(uniform_yaws(instance.relay_radios, count), expected, atol=1e-12)


def test_unlimited_ground_station_has_the_single_yaw_zero():
    """An unlimited GS has gs_yaws == [0], whatever yaw_count and seed GS yaws say."""
    instance = _instance([(200.0, 100.0)], gs={"radios": "unlimited"}, relays={"radios": 3})
    params = GridParameters(ring_step_m=60.0, angle_step_deg=30.0, yaw_count=5)
    seed = _seed(instance, 1.0, [(100.0, 50.0, 0.4)])
    grid = discretize(instance, params, [seed])
    assert grid.gs_yaws.tolist() == [0.0]
    assert uniform_yaws(RadioLayout(None), 5).tolist() == [0.0]
    assert all(len(y) in (5, 6) for y in grid.site_yaws)


# --------------------------------------------------------------------------- parameters


@pytest.mark.parametrize(
    "bad",
    [
        {"kind": "hex"},
        {"ring_step_m": 0.0},
        {"ring_step_m": -50.0},
        {"ring_step_m": math.nan},
        {"angle_step_deg": 0.0},
        {"angle_step_deg": -15.0},
        {"square_step_m": 0.0},
        {"segment_step_m": -1.0},
        {"corridor_m": -1.0},
        {"yaw_count": 0},
        {"yaw_count": -2},
        # the command line's ranges: steps of 0.1 m and 0.01 deg at least, 360 yaws at most
        {"ring_step_m": 0.05},
        {"square_step_m": 0.05},
        {"angle_step_deg": 0.005},
        {"angle_step_deg": 360.5},
        {"yaw_count": 361},
    ],
)
def test_grid_parameters_reject_bad_values(bad):
    """GridParameters raises InputError naming the field for a bad kind or an out-of-range value."""
    with pytest.raises(InputError, match=rf"^<argument>: {next(iter(bad))}: must "):
        GridParameters(**bad)


@pytest.mark.parametrize(
    "bad",
    [
        {"segment_step_m": math.nan},
        {"corridor_m": math.nan},
        {"ring_step_m": math.inf},
        {"yaw_count": 2.5},
    ],
)
def test_grid_parameters_reject_non_finite_and_non_integer_values(bad):
    """GridParameters raises InputError naming the field for NaN/infinite steps and 2.5 yaws."""
    with pytest.raises(InputError, match=rf"^<argument>: {next(iter(bad))}: must be an? "):
        GridParameters(**bad)


@pytest.mark.parametrize(
    "good",
    [
        {"segment_step_m": 0.0},
        {"corridor_m": 0.0},
        {"corridor_m": None},
        {"ring_step_m": 0.1},
        {"square_step_m": 0.1},
        {"angle_step_deg": 0.01},
        {"angle_step_deg": 360.0},
        {"yaw_count": 360},
    ],
)
def test_grid_parameters_accept_boundary_values(good):
    """segment_step_m = 0 (no segment points), corridor_m = 0 and None, and the range ends."""
    assert getattr(GridParameters(**good), next(iter(good))) == next(iter(good.values()))


def test_records_are_json_and_contain_the_parameters(far):
    """Both records survive json.dumps/loads and hold every parameter and the grid counts."""
    params = GridParameters(
        kind="polar", ring_step_m=60.0, angle_step_deg=20.0, corridor_m=None, yaw_count=3
    )
    fields = {f.name: getattr(params, f.name) for f in dataclasses.fields(GridParameters)}
    assert json.loads(json.dumps(params.record())) == fields
    seed = _seed(far, 0.2, [(101.5, 202.25, 0.1)])
    grid = discretize(far, params, [seed])
    record = json.loads(json.dumps(grid.record()))
    for name, value in fields.items():
        assert record[name] == value
    assert record["sites"] == len(grid.sites)
    assert record["seeded_sites"] == 1
    assert record["seeds"] == 1
    assert record["gs_yaws"] == len(grid.gs_yaws) == 4
    assert record["yaws_per_site_max"] == 4
