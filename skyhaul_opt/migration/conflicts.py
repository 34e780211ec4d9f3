"""The conflict graph of a migration's horizontal phase (Alg. 2, step 2).

One vertex per move with a horizontal leg. Two moves conflict when their ground tracks come
within the safety distance: they cannot fly at the same altitude at the same time. A move also
conflicts with every UAV that stays put (it hovers at the operating altitude) within the safety
distance of its track; those moves are marked, and they may not use the operating altitude.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skyhaul_opt.migration.moves import Move


def segment_distance(p1, p2, q1, q2) -> float:
    """Smallest distance between the segments ``p1 p2`` and ``q1 q2`` (2-D or 3-D)."""
    p1, p2, q1, q2 = (np.asarray(v, dtype=float) for v in (p1, p2, q1, q2))
    d1, d2, r = p2 - p1, q2 - q1, p1 - q1
    a, e, f = float(d1 @ d1), float(d2 @ d2), float(d2 @ r)
    if a <= 1e-18 and e <= 1e-18:
        return float(np.linalg.norm(r))
    if a <= 1e-18:
        s, t = 0.0, min(max(f / e, 0.0), 1.0)
    else:
        c = float(d1 @ r)
        if e <= 1e-18:
            s, t = min(max(-c / a, 0.0), 1.0), 0.0
        else:
            b = float(d1 @ d2)
            denom = a * e - b * b
            s = min(max((b * f - c * e) / denom, 0.0), 1.0) if denom > 1e-18 else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                s, t = min(max(-c / a, 0.0), 1.0), 0.0
            elif t > 1.0:
                s, t = min(max((b - c) / a, 0.0), 1.0), 1.0
    return float(np.linalg.norm(p1 + d1 * s - (q1 + d2 * t)))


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
