"""The ``paradise`` suite: the paper's large-scale simulation on synthetic evacuation zones.

The paper draws its topologies from the evacuation-zone map of Paradise, CA: 14 zones, a GS
at each zone's centre, 10 topologies per zone with 5, 10 and 20 application UAVs, demands
uniform in 100 Mbps-1 Gbps, 3-radio relays and a GS with "enough radio capacity" (section
"Large Scale Simulations"). The map is not available here, so the zones are a **synthetic
stand-in of the same scale**: 14 Voronoi cells over a 6 x 8 km box (about the town's extent),
made compact by three Lloyd iterations from uniform generator points. Cells are computed on a
10 m raster of the box; the GS sits at its cell's centroid, and applications are uniform in
the cell (rejection sampling on the raster's cells, jittered inside each cell), at least 50 m
from the GS and 30 m from each other.

Every (zone, topology, size) instance is an independent draw from
``numpy.random.default_rng((seed, zone, topology, size))`` with zone and topology counted from
1; the zones come from ``default_rng((seed, 0))``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

BOX_M = (6000.0, 8000.0)  # east-west, north-south extent
ZONES = 14
TOPOLOGIES = 10
SIZES = (5, 10, 20)
RASTER_M = 10.0
LLOYD_ITERATIONS = 3
DEMAND_MBPS = (100, 1000)
MIN_RADIUS_M = 50.0
MIN_GAP_M = 30.0


@dataclass(frozen=True)
class Zones:
    """The synthetic zones: generator points, centroids and the raster's cell labels."""

    generators: np.ndarray  # (ZONES, 2)
    centroids: np.ndarray  # (ZONES, 2)
    cells: np.ndarray  # (N, 2) raster cell centres
    label: np.ndarray  # (N,) zone of each raster cell

    def area_km2(self, zone: int) -> float:
        """Area of a zone (km^2)."""
        return float(np.count_nonzero(self.label == zone)) * RASTER_M**2 / 1e6


def _raster() -> np.ndarray:
    xs = np.arange(RASTER_M / 2, BOX_M[0], RASTER_M)
    ys = np.arange(RASTER_M / 2, BOX_M[1], RASTER_M)
    gx, gy = np.meshgrid(xs, ys)
    return np.column_stack([gx.ravel(), gy.ravel()])


def _nearest(points: np.ndarray, generators: np.ndarray) -> np.ndarray:
    from scipy.spatial import cKDTree

    return cKDTree(generators).query(points)[1]


def make_zones(seed: int = 1) -> Zones:
    """The 14 zones of the suite (deterministic in ``seed``)."""
    rng = np.random.default_rng((seed, 0))
    generators = rng.uniform((0.0, 0.0), BOX_M, size=(ZONES, 2))
    cells = _raster()
    for _ in range(LLOYD_ITERATIONS):
        label = _nearest(cells, generators)
        # a generator that owns no raster cell (possible only for pathological seeds) stays
        generators = np.array(
            [
                cells[label == z].mean(axis=0) if (label == z).any() else generators[z]
                for z in range(ZONES)
            ]
        )
    label = _nearest(cells, generators)
    if len(np.unique(label)) < ZONES:
        raise ValueError(f"seed {seed}: a zone owns no raster cell; use another seed")
    centroids = np.array([cells[label == z].mean(axis=0) for z in range(ZONES)])
    return Zones(generators, centroids, cells, label)


def _applications(rng: np.random.Generator, zones: Zones, zone: int, count: int) -> list[dict]:
    inside = zones.cells[zones.label == zone]
    gs = zones.centroids[zone]
    apps: list[dict[str, Any]] = []
    while len(apps) < count:
        cell = inside[int(rng.integers(len(inside)))]
        x, y = cell + rng.uniform(-RASTER_M / 2, RASTER_M / 2, size=2) - gs
        if math.hypot(x, y) < MIN_RADIUS_M:
            continue
        if any(math.hypot(x - a["x"], y - a["y"]) < MIN_GAP_M for a in apps):
            continue
        apps.append(
            {
                "id": f"A{len(apps) + 1}",
                "x": round(float(x), 3),
                "y": round(float(y), 3),
                "demand_mbps": int(rng.integers(DEMAND_MBPS[0], DEMAND_MBPS[1] + 1)),
            }
        )
    return apps


def paradise_document(seed: int, zones: Zones, zone: int, topology: int, size: int) -> dict:
    """One instance: ``size`` applications in ``zone`` around the GS at its centroid."""
    rng = np.random.default_rng((seed, zone + 1, topology + 1, size))
    cx, cy = zones.centroids[zone]
    return {
        "name": f"paradise-z{zone + 1:02d}-t{topology + 1:02d}-a{size:02d}",
        "description": (
            f"skyhaul generate paradise --seed {seed}: synthetic zone {zone + 1} of 14"
            f" ({zones.area_km2(zone):.2f} km^2, GS at its centroid {cx:.0f} m E,"
            f" {cy:.0f} m N of the box's SW corner), topology {topology + 1}, {size}"
            " applications; 3-radio relays, unlimited GS, demands 100-1000 Mbps"
        ),
        "radio_profile": "wap60g-paper",
        "ground_station": {"radios": "unlimited"},
        "relays": {"radios": 3},
        "applications": _applications(rng, zones, zone, size),
    }


def paradise_documents(seed: int = 1) -> list[dict[str, Any]]:
    """All 420 instances of the ``paradise`` suite, in a fixed order."""
    zones = make_zones(seed)
    return [
        paradise_document(seed, zones, zone, topology, size)
        for size in SIZES
        for zone in range(ZONES)
        for topology in range(TOPOLOGIES)
    ]
