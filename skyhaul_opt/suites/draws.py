"""Random draws shared by the suites: applications scattered around the GS(s), and the filter."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, cast

import numpy as np


def scattered_applications(
    rng: np.random.Generator,
    count: int,
    distance_m: tuple[float, float],
    demand_mbps: tuple[int, int],
    min_gap_m: float,
    centres: Sequence[tuple[float, float]] = ((0.0, 0.0),),
    avoid: Sequence[tuple[float, float]] = (),
) -> list[dict[str, Any]]:
    """``count`` applications at a uniform distance and bearing, at least ``min_gap_m`` apart.

    Each is drawn around one of ``centres`` (the GS at the origin by default; with several, a
    uniformly chosen one, drawn first) and keeps ``min_gap_m`` from the points in ``avoid``
    too. Each has a uniform whole-Mbps demand in ``demand_mbps`` (both ends included); a draw
    too close to an earlier application or an avoided point is discarded and drawn again (the
    stream moves on).
    """
    apps: list[dict[str, Any]] = []
    while len(apps) < count:
        cx, cy = centres[int(rng.integers(len(centres)))] if len(centres) > 1 else centres[0]
        r = float(rng.uniform(*distance_m))
        theta = float(rng.uniform(0.0, 360.0))
        x = cx + r * math.cos(math.radians(theta))
        y = cy + r * math.sin(math.radians(theta))
        others = [(a["x"], a["y"]) for a in apps] + list(avoid)
        if any(math.hypot(x - ox, y - oy) < min_gap_m for ox, oy in others):
            continue
        apps.append(
            {
                "id": f"A{len(apps) + 1}",
                "x": round(x, 3),
                "y": round(y, 3),
                "demand_mbps": int(rng.integers(demand_mbps[0], demand_mbps[1] + 1)),
            }
        )
    return apps


def method_serves(document: dict[str, Any], method: str, max_relays: int) -> bool:
    """Whether ``method`` finds a verified configuration at ``lambda = 1``, small enough.

    The chain bound is checked first: when it exceeds ``max_relays`` no configuration is small
    enough, and the method need not run.

    Parameters
    ----------
    document
        The instance document.
    method
        The method to run (a name of :data:`skyhaul_opt.methods.METHODS`).
    max_relays
        The most relays the configuration may use.
    """
    from skyhaul_opt.bounds import chain_lower_bound
    from skyhaul_opt.errors import SkyhaulError
    from skyhaul_opt.instance import instance_from_document
    from skyhaul_opt.solving import solve

    instance = instance_from_document(document)
    bound = chain_lower_bound(instance)
    if bound is None or bound > max_relays:  # a cheap proof that the method needs more
        return False
    try:
        result = solve(instance, method, 1.0)
    except SkyhaulError:  # refused (a work limit)
        return False
    return result.feasible and cast(int, result.relays) <= max_relays  # feasible: a report
