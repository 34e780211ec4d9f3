"""Random instance documents, deterministic for a given random generator.

Used by the benchmarks and tests: applications scattered in a disc around the GS (rejecting
points closer than the safety distance to the GS or to each other), uniform demands, and the
radio layouts of the paper's large-scale simulation by default (3-radio relays, a GS with
"enough radio capacity", i.e. unlimited).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np


def scattered_applications(
    rng: np.random.Generator,
    count: int,
    radius_m: float,
    demand_mbps: tuple[float, float] = (100.0, 1000.0),
    min_radius_m: float = 50.0,
    min_gap_m: float = 30.0,
) -> list[dict[str, Any]]:
    """Application entries uniformly distributed in a disc (area-uniform).

    Parameters
    ----------
    rng
        The random generator (the output is a deterministic function of its state).
    count
        Number of applications.
    radius_m
        Radius of the disc around the GS.
    demand_mbps
        Range of the uniform demand.
    min_radius_m, min_gap_m
        Smallest distance to the GS, and between applications.
    """
    apps: list[dict[str, Any]] = []
    attempts = 0
    while len(apps) < count:
        attempts += 1
        if attempts > 10000 * count:
            raise ValueError("cannot place the applications: the disc is too crowded")
        r = radius_m * math.sqrt(rng.uniform(0.0, 1.0))
        theta = rng.uniform(0.0, 2 * math.pi)
        x, y = r * math.cos(theta), r * math.sin(theta)
        if r < min_radius_m or any(math.hypot(x - a["x"], y - a["y"]) < min_gap_m for a in apps):
            continue
        apps.append(
            {
                "id": f"A{len(apps) + 1}",
                "x": round(x, 3),
                "y": round(y, 3),
                "demand_mbps": round(float(rng.uniform(*demand_mbps)), 3),
            }
        )
    return apps


def random_document(
    rng: np.random.Generator,
    name: str,
    count: int,
    radius_m: float,
    gs_radios: int | str = "unlimited",
    relay_radios: int = 3,
    demand_mbps: tuple[float, float] = (100.0, 1000.0),
    description: str = "",
) -> dict[str, Any]:
    """An instance document with scattered applications."""
    return {
        "name": name,
        "description": description,
        "radio_profile": "wap60g-paper",
        "ground_station": {"radios": gs_radios},
        "relays": {"radios": relay_radios},
        "applications": scattered_applications(rng, count, radius_m, demand_mbps),
    }
