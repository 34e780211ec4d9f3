"""The conflict graph of a migration's horizontal phase (Alg. 2, step 2).

One vertex per move with a horizontal leg. Two moves conflict when their ground tracks come
within the safety distance: they cannot fly at the same altitude at the same time. A move also
conflicts with every UAV that stays put (it hovers at the operating altitude) within the safety
distance of its track; those moves are marked, and they may not use the operating altitude.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from skyhaul_opt.migration.moves import Move


def _point_segment(px, py, pz, ax, ay, az, dx, dy, dz) -> float:
    """Distance from point ``p`` to the segment from ``a`` along ``d`` (scalars: hot path)."""
    length = dx * dx + dy * dy + dz * dz
    t = 0.0
    if length > 0.0:
        t = min(max(((px - ax) * dx + (py - ay) * dy + (pz - az) * dz) / length, 0.0), 1.0)
    return math.sqrt((ax + t * dx - px) ** 2 + (ay + t * dy - py) ** 2 + (az + t * dz - pz) ** 2)


def _xyz(point) -> tuple[float, float, float]:
    return (float(point[0]), float(point[1]), float(point[2]) if len(point) > 2 else 0.0)


def segment_distance(p1, p2, q1, q2) -> float:
    """Smallest distance between the segments ``p1 p2`` and ``q1 q2`` (2-D or 3-D).

    The least of the four endpoint-to-segment distances and, for segments that are not
    parallel, the distance at the closest pair of the two lines, clamped into both segments.
    Every candidate is the distance of two actual points of the segments, so the result never
    falls below the true minimum; it is the true minimum when that lies at an endpoint, and
    the line solution otherwise (well conditioned unless the segments are nearly parallel, and
    then the minimum is at an endpoint or the segments cross). Plain floats: this runs for
    every pair of moves.
    """
    (px, py, pz), (qx, qy, qz) = _xyz(p1), _xyz(q1)
    p2x, p2y, p2z = _xyz(p2)
    q2x, q2y, q2z = _xyz(q2)
    ux, uy, uz = p2x - px, p2y - py, p2z - pz
    vx, vy, vz = q2x - qx, q2y - qy, q2z - qz
    best = min(
        _point_segment(px, py, pz, qx, qy, qz, vx, vy, vz),
        _point_segment(p2x, p2y, p2z, qx, qy, qz, vx, vy, vz),
        _point_segment(qx, qy, qz, px, py, pz, ux, uy, uz),
        _point_segment(q2x, q2y, q2z, px, py, pz, ux, uy, uz),
    )
    a = ux * ux + uy * uy + uz * uz
    e = vx * vx + vy * vy + vz * vz
    b = ux * vx + uy * vy + uz * vz
    denom = a * e - b * b  # = a e sin^2 of the angle between them
    if a > 0.0 and e > 0.0 and denom > 0.0:
        rx, ry, rz = px - qx, py - qy, pz - qz
        c = ux * rx + uy * ry + uz * rz
        f = vx * rx + vy * ry + vz * rz
        s = min(max((b * f - c * e) / denom, 0.0), 1.0)
        t = min(max((a * f - b * c) / denom, 0.0), 1.0)
        gap = math.sqrt(
            (px + s * ux - qx - t * vx) ** 2
            + (py + s * uy - qy - t * vy) ** 2
            + (pz + s * uz - qz - t * vz) ** 2
        )
        best = min(best, gap)
    return best


@dataclass
class ConflictGraph:
    """Moves with a horizontal leg, their conflicts, and which must leave the operating altitude."""

    moves: list[Move]
    edges: list[tuple[int, int]]
    near_stay: list[bool]

    def adjacency(self) -> list[set[int]]:
        """Neighbours of every move."""
        found: list[set[int]] = [set() for _ in self.moves]
        for a, b in self.edges:
            found[a].add(b)
            found[b].add(a)
        return found


def conflict_graph(moves: list[Move], safety: float) -> ConflictGraph:
    """Build the conflict graph of the horizontal phase.

    Parameters
    ----------
    moves
        Every vehicle's move (those without a horizontal leg are the ones that stay).
    safety
        The safety distance (m).
    """
    flying = [m for m in moves if m.length > 1e-9]
    staying = [m for m in moves if m.length <= 1e-9]  # hover at the operating altitude
    edges = []
    for a in range(len(flying)):
        for b in range(a + 1, len(flying)):
            gap = segment_distance(flying[a].start, flying[a].end, flying[b].start, flying[b].end)
            if gap < safety:
                edges.append((a, b))
    near = [
        any(segment_distance(m.start, m.end, s.start, s.start) < safety for s in staying)
        for m in flying
    ]
    return ConflictGraph(flying, edges, near)
