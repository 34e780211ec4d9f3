"""The contraction region of a pair of relays, and its candidate points.

The paper's Fig. "Bounding feasible region for contraction": one relay can replace a pair only
inside the intersection of one disc per neighbour of the pair, centred on the neighbour with
radius ``max_range`` of the traffic on its link (perfect alignment assumed). The candidates are
the region's vertices (pairwise circle crossings inside every disc) and their centroid;
:mod:`.contraction` tries them.

References
----------
R. K. Sheshadri et al., "SkyHaul", section "SkyHaul Design", angular optimization.
"""

from __future__ import annotations

import numpy as np

INSIDE_TOL = 1e-7  # m: a crossing this far outside a disc still counts as inside


def disc_vertices(centres: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Vertices of the intersection of discs: pairwise circle crossings inside every disc."""
    centres, radii = np.asarray(centres, dtype=float), np.asarray(radii, dtype=float)
    a, b = np.triu_indices(len(centres), k=1)
    delta = centres[b] - centres[a]
    gap = np.hypot(delta[:, 0], delta[:, 1])
    ra, rb = radii[a], radii[b]
    crossing = (gap > 0) & (gap <= ra + rb) & (gap >= np.abs(ra - rb))
    if not crossing.any():
        return np.zeros((0, 2))
    a, delta, gap, ra, rb = a[crossing], delta[crossing], gap[crossing], ra[crossing], rb[crossing]
    along = (ra * ra - rb * rb + gap * gap) / (2 * gap)
    height = np.sqrt(np.maximum(ra * ra - along * along, 0.0))
    base = centres[a] + (along / gap)[:, None] * delta
    normal = np.column_stack([-delta[:, 1], delta[:, 0]]) / gap[:, None]
    # both crossings of each pair, in pair order (+ then -), as the scan order breaks ties
    points = np.stack([base + height[:, None] * normal, base - height[:, None] * normal], axis=1)
    points = points.reshape(-1, 2)
    reach = np.hypot(
        points[:, None, 0] - centres[None, :, 0], points[:, None, 1] - centres[None, :, 1]
    )
    return points[np.all(reach <= radii + INSIDE_TOL, axis=1)]


def contraction_points(centres: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """The paper's candidates: the region's vertices and their centroid (empty: no region)."""
    vertices = disc_vertices(centres, radii)
    if len(vertices):
        return np.vstack([vertices, vertices.mean(axis=0)])
    # no crossing inside: the region is one whole disc (inside all others) or empty
    for k in np.argsort(radii):
        if np.all(np.hypot(*(centres - centres[k]).T) + radii[k] <= radii + INSIDE_TOL):
            target = centres.mean(axis=0)
            offset = target - centres[k]
            norm = float(np.hypot(*offset))
            if norm <= radii[k]:
                return target.reshape(1, 2)
            return (centres[k] + offset / norm * radii[k]).reshape(1, 2)
    return np.zeros((0, 2))
