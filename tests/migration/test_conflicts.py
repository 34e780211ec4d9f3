"""The conflict graph: segment distances and conflicts against independent computations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from skyhaul_opt.migration.conflicts import conflict_graph, segment_distance
from skyhaul_opt.migration.moves import Move

SAFETY = 10.0


def point_to_segment(p, a, b):
    """Distance from point ``p`` to segment ``a b`` (projection, clamped)."""
    p, a, b = (np.asarray(v, dtype=float) for v in (p, a, b))
    d = b - a
    length = float(d @ d)
    t = 0.0 if length == 0.0 else min(max(float((p - a) @ d) / length, 0.0), 1.0)
    return float(np.linalg.norm(a + t * d - p))


def _orientation(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def reference_distance_2d(p1, p2, q1, q2):
    """Distance of two plane segments: 0 if they cross, else the least endpoint distance.

    Touching and collinear overlapping segments give 0 through the endpoint distances.
    """
    d1, d2 = _orientation(q1, q2, p1), _orientation(q1, q2, p2)
    d3, d4 = _orientation(p1, p2, q1), _orientation(p1, p2, q2)
    if d1 * d2 < 0 and d3 * d4 < 0:
        return 0.0
    return min(
        point_to_segment(p1, q1, q2),
        point_to_segment(p2, q1, q2),
        point_to_segment(q1, p1, p2),
        point_to_segment(q2, p1, p2),
    )


coordinate = st.floats(-50, 50, allow_nan=False, allow_subnormal=False)
lattice = st.integers(-3, 3).map(float)
plane_point = st.one_of(st.tuples(coordinate, coordinate), st.tuples(lattice, lattice))


@settings(max_examples=400, deadline=None)
@given(plane_point, plane_point, plane_point, plane_point)
def test_segment_distance_matches_the_endpoint_reference_in_the_plane(p1, p2, q1, q2):
    """In 2-D, segment_distance equals the crossing/endpoint reference.

    Lattice points bring parallel, collinear, degenerate and touching segments. Nearly parallel
    segments (angles below ~1e-8 rad) are treated as parallel, which costs up to about
    1e-8 x their length: the tolerance allows that much rounding, and nothing like a metre.
    """
    expected = reference_distance_2d(p1, p2, q1, q2)
    tolerance = 1e-9 + 1e-7 * (math.dist(p1, p2) + math.dist(q1, q2))
    assert segment_distance(p1, p2, q1, q2) == pytest.approx(expected, abs=tolerance)
    assert segment_distance(q2, q1, p2, p1) == pytest.approx(expected, abs=tolerance)


def test_nearly_parallel_segments_lose_only_rounding():
    """Hypothesis' case: segments 6e-8 rad apart in angle are off by 1e-8 m, no more."""
    got = segment_distance((0.0, 5.960464477539063e-08), (6.0, 0.0), (0.0, 0.0), (1.0, 0.0))
    assert got == pytest.approx(5.960464477539063e-08 * 5 / 6, abs=2e-8)


space_point = st.tuples(coordinate, coordinate, coordinate)


@settings(max_examples=100, deadline=None)
@given(space_point, space_point, space_point, space_point)
def test_segment_distance_in_space_is_the_sampled_minimum(p1, p2, q1, q2):
    """In 3-D it is at most the sampled minimum, and within the sampling error of it.

    The sampling error is the segments' lengths over the sample count (Lipschitz bound).
    """
    p1, p2, q1, q2 = (np.array(v) for v in (p1, p2, q1, q2))
    steps = 401
    s = np.linspace(0.0, 1.0, steps)
    on_p = p1 + s[:, None] * (p2 - p1)
    on_q = q1 + s[:, None] * (q2 - q1)
    sampled = np.linalg.norm(on_p[:, None, :] - on_q[None, :, :], axis=-1).min()
    exact = segment_distance(p1, p2, q1, q2)
    lengths = np.linalg.norm(p2 - p1) + np.linalg.norm(q2 - q1)
    rounding = 1e-9 + 1e-7 * lengths  # nearly parallel segments, as in the plane
    assert exact <= sampled + rounding
    assert sampled <= exact + lengths / (steps - 1) + rounding


def test_crossing_and_parallel_segments_have_the_textbook_distances():
    """A plus sign is 0 apart; parallel segments 3 apart; a point 5 from a segment's end."""
    assert segment_distance((-1, 0), (1, 0), (0, -1), (0, 1)) == pytest.approx(0.0)
    assert segment_distance((0, 0), (10, 0), (2, 3), (8, 3)) == pytest.approx(3.0)
    assert segment_distance((0, 0), (1, 0), (4, 4), (4, 4)) == pytest.approx(5.0)
    assert segment_distance((0, 0, 0), (0, 0, 0), (3, 4, 0), (3, 4, 0)) == pytest.approx(5.0)


def _random_moves(rng, count):
    moves = []
    for k in range(count):
        start = tuple(rng.integers(-6, 7, 2) * 5.0)
        end = start if rng.random() < 0.3 else tuple(rng.integers(-6, 7, 2) * 5.0)
        moves.append(Move(f"V{k}", "relay", start, end))
    return moves


@pytest.mark.parametrize("seed", range(20))
def test_conflict_graph_matches_pairwise_reference_distances(seed):
    """Edges and near_stay are exactly the pairs closer than the safety distance.

    Flying moves are the ones with a horizontal leg; an edge joins exactly the pairs whose
    tracks come closer than the safety distance; near_stay marks exactly the moves passing
    closer than it to a vehicle that stays. Lattice coordinates make separations of exactly
    the safety distance common: they must not count.
    """
    rng = np.random.default_rng(seed)
    moves = _random_moves(rng, 12)
    graph = conflict_graph(moves, SAFETY)
    flying = [m for m in moves if math.dist(m.start, m.end) > 0]
    staying = [m for m in moves if math.dist(m.start, m.end) == 0]
    assert graph.moves == flying
    expected = {
        (a, b)
        for a in range(len(flying))
        for b in range(a + 1, len(flying))
        if reference_distance_2d(flying[a].start, flying[a].end, flying[b].start, flying[b].end)
        < SAFETY
    }
    assert set(graph.edges) == expected
    assert graph.near_stay == [
        any(point_to_segment(s.start, m.start, m.end) < SAFETY for s in staying) for m in flying
    ]
    adjacency = graph.adjacency()
    for a, b in expected:
        assert b in adjacency[a] and a in adjacency[b]
    assert sum(len(n) for n in adjacency) == 2 * len(expected)


@pytest.mark.parametrize(
    ("p1", "p2", "q1", "q2", "expected"),
    [
        # a 1.2e-7 m segment touching another: short is not parallel (it once gave 0.0078)
        ((0.0, 0.0), (0.0, 1.192092896e-07), (0.0, 0.0), (0.0078125, 0.0), 0.0),
        ((0.0078125, 0.0), (0.0, 0.0), (0.0, 1.192092896e-07), (0.0, 0.0), 0.0),
        # the short segment's far end is the closest point (it once gave the near end's)
        ((0.0, 0.0), (0.0, 1.192092896e-07), (0.0, 0.0625), (0.0078125, 0.0), None),
        # 1e-6 rad apart, sharing an end: nearly parallel, still exact
        ((0.0, 0.0), (0.0, -2.0), (0.0, 0.0), (1e-05, -11.0), 0.0),
    ],
)
def test_short_and_nearly_parallel_segments_found_by_hypothesis(p1, p2, q1, q2, expected):
    """Cases hypothesis found: both argument orders equal the endpoint reference."""
    reference = reference_distance_2d(p1, p2, q1, q2)
    if expected is not None:
        assert reference == expected
    for args in ((p1, p2, q1, q2), (q2, q1, p2, p1)):
        assert segment_distance(*args) == pytest.approx(reference, abs=1e-12)
