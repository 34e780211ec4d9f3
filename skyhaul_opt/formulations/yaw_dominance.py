"""Yaw dominance: yaws of a node that are never better than another of its yaws.

Yaw ``q`` dominates ``o`` at a node when it serves every neighbour by the same radio and no
farther off boresight (strictly closer somewhere, or equally and listed first). With a
capacity that falls with the off-boresight angle (``b, c, e <= 0``), ``o`` can then be
dropped from the MILP without changing its optimum: any solution using ``o`` stays feasible
with ``q``, every link's capacity being at least as high.
"""

from __future__ import annotations

from typing import cast

import numpy as np

from skyhaul_opt.formulations.kinds import GS
from skyhaul_opt.geometry import serving_radio
from skyhaul_opt.instance.model import RadioLayout


def _take(values: np.ndarray, index: np.ndarray, missing) -> np.ndarray:
    """``values[index]`` where ``index >= 0``, ``missing`` where it is -1 (no yaw variable)."""
    out = np.full(len(index), missing, dtype=values.dtype if len(values) else type(missing))
    present = index >= 0
    out[present] = values[index[present]]
    return out


def drop_dominated_yaws(instance, kind, positions, links, yaw_node, yaw_value, combo, reductions):
    """Remove yaws that are never better than another yaw of the same node."""
    c_link, c_yi, c_yj, c_ri, c_rj, c_cap = combo
    p = instance.profile
    monotone = p.b <= 0 and p.c <= 0 and p.e <= 0
    dropped = np.zeros(len(yaw_node), dtype=bool)
    if monotone:
        for node in np.unique(yaw_node):
            variables = np.flatnonzero(yaw_node == node)
            if len(variables) < 2:
                continue
            incident = np.flatnonzero((links[:, 0] == node) | (links[:, 1] == node))
            if len(incident) == 0:
                continue
            layout = instance.sites[node].radios if kind[node] == GS else instance.relay_radios
            other = np.where(links[incident, 0] == node, links[incident, 1], links[incident, 0])
            delta = positions[other] - positions[node]
            bearings = np.arctan2(delta[:, 1], delta[:, 0])
            dominated = dominated_yaws(layout, bearings, yaw_value[variables])
            dropped[variables[dominated]] = True
    keep_combo = ~(_take(dropped, c_yi, False) | _take(dropped, c_yj, False))
    reductions["yaws_dominated"] = int(dropped.sum())
    # renumber yaw variables
    kept = np.flatnonzero(~dropped)
    renumber = np.full(len(yaw_node), -1)
    renumber[kept] = np.arange(len(kept))
    c_yi = _take(renumber, c_yi, -1)
    c_yj = _take(renumber, c_yj, -1)
    combo = tuple(v[keep_combo] for v in (c_link, c_yi, c_yj, c_ri, c_rj, c_cap))
    return (*combo, yaw_node[kept], yaw_value[kept])


def dominated_yaws(layout: RadioLayout, bearings: np.ndarray, yaws: np.ndarray) -> np.ndarray:
    """Which yaws of a node are dominated by another yaw of the same node.

    Yaw ``q`` dominates ``o`` when it serves every neighbour by the same radio and no farther
    off boresight, and strictly closer somewhere (or equally, and ``q`` is listed first).
    """
    radio, alpha = serving_radio(bearings[None, :], yaws[:, None], layout.offsets_array)
    size = np.abs(alpha)
    same_radio = (radio[:, None, :] == radio[None, :, :]).all(axis=2)
    no_worse = (size[None, :, :] <= size[:, None, :] + 1e-12).all(axis=2)  # [o, o'] o' <= o
    # a 3-D reduction: an array (not the scalar a 1-D one would give)
    strictly = cast("np.ndarray", (size[None, :, :] < size[:, None, :] - 1e-12).any(axis=2))
    better = same_radio & no_worse
    count = len(yaws)
    dominated = np.zeros(count, dtype=bool)
    for o in range(count):
        for q in range(count):
            if q == o or dominated[q]:
                continue
            if better[o, q] and (strictly[o, q] or q < o):
                dominated[o] = True
                break
    return dominated
