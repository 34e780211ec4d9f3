"""Random draws shared by the suites: applications scattered around the GS."""

from __future__ import annotations

import math
from typing import Any

import numpy as np


def scattered_applications(
    rng: np.random.Generator,
    count: int,
    distance_m: tuple[float, float],
    demand_mbps: tuple[int, int],
    min_gap_m: float,
) -> list[dict[str, Any]]:
    """``count`` applications at a uniform distance and bearing, at least ``min_gap_m`` apart.

    Each has a uniform whole-Mbps demand in ``demand_mbps`` (both ends included); a draw too
    close to an earlier application is discarded and drawn again (the stream moves on).
    """
    apps: list[dict[str, Any]] = []
    while len(apps) < count:
        r = float(rng.uniform(*distance_m))
        theta = float(rng.uniform(0.0, 360.0))
        x, y = r * math.cos(math.radians(theta)), r * math.sin(math.radians(theta))
        if any(math.hypot(x - a["x"], y - a["y"]) < min_gap_m for a in apps):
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
