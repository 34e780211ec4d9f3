"""The ``paradise-multi`` suite: the paradise zones, each with its neighbours' GSs as candidates.

Every instance is a ``paradise-enough`` instance (:mod:`.paradise`: the same zones, draws and
applications, the GS at its zone's centroid with ``ceil(total demand / cap)`` radios, the
paper's "enough radio capacity" in the reading of DESIGN's correction) whose one GS becomes a
list of sites: the zone's own GS, fixed, at the origin, and one candidate at the centroid of
each neighbouring zone, in the zone's local frame, with as many radios and no uplink limit.
Two zones neighbour each other when their cells on the suite's 10 m raster share an edge.
A candidate closer than the safety distance to an application is left out (it would be
refused by the instance reader); the description lists the candidates.

References
----------
R. K. Sheshadri et al., "SkyHaul", sections "Large Scale Simulations" and "Leveraging
Multiple Ground Stations".
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from skyhaul_opt.instance.model import FlightParameters
from skyhaul_opt.suites.paradise import (
    BOX_M,
    RASTER_M,
    SIZES,
    TOPOLOGIES,
    ZONES,
    Zones,
    make_zones,
    paradise_document,
    parse_gs_radios,
    profile_cap_mbps,
)

SUITE = "paradise-multi"
RULE = parse_gs_radios("enough")


def zone_neighbours(zones: Zones) -> list[list[int]]:
    """Per zone, the zones whose raster cells share an edge with its own (ascending)."""
    columns = len(np.arange(RASTER_M / 2, BOX_M[0], RASTER_M))
    grid = zones.label.reshape(-1, columns)  # rows run north, columns east (as the raster)
    pairs = set()
    for a, b in ((grid[:, :-1], grid[:, 1:]), (grid[:-1, :], grid[1:, :])):
        differ = a != b
        pairs |= set(zip(a[differ].tolist(), b[differ].tolist(), strict=True))
    found: list[set[int]] = [set() for _ in range(ZONES)]
    for a, b in pairs:
        found[a].add(b)
        found[b].add(a)
    return [sorted(n) for n in found]


def _sites(zones: Zones, zone: int, neighbours: list[int], document: dict) -> list[dict]:
    """The zone's GS (fixed, at the origin) and a candidate per neighbour's centroid."""
    radios = document["ground_station"]["radios"]
    own = {"id": "GS", "x": 0.0, "y": 0.0, "radios": radios, "fixed": True}
    sites: list[dict[str, Any]] = [own]
    safety = FlightParameters().safety_distance
    cx, cy = zones.centroids[zone]
    for other in neighbours:
        x, y = (float(v) for v in zones.centroids[other] - (cx, cy))
        if any(math.hypot(x - a["x"], y - a["y"]) < safety for a in document["applications"]):
            continue
        sites.append(
            {"id": f"GS-Z{other + 1:02d}", "x": round(x, 3), "y": round(y, 3), "radios": radios}
        )
    return sites


def paradise_multi_documents(seed: int = 1) -> list[dict[str, Any]]:
    """All 420 instances of the suite, in the paradise suites' order (size, zone, topology).

    Parameters
    ----------
    seed
        The suite's seed: it fixes the zones and every draw (those of ``paradise-enough``).

    Returns
    -------
    list[dict]
        The instance documents.
    """
    zones = make_zones(seed)
    neighbours = zone_neighbours(zones)
    cap = profile_cap_mbps()
    documents = []
    for size in SIZES:
        for zone in range(ZONES):
            for topology in range(TOPOLOGIES):
                document = paradise_document(seed, zones, zone, topology, size, RULE, cap)
                sites = _sites(zones, zone, neighbours[zone], document)
                candidates = ", ".join(s["id"] for s in sites[1:])
                name = document["name"].replace(RULE.suite, SUITE, 1)
                description = document["description"].replace(
                    f"skyhaul generate {RULE.arguments}", f"skyhaul generate {SUITE}", 1
                )
                del document["ground_station"]
                documents.append(
                    {
                        **document,
                        "name": name,
                        "description": f"{description}; the zone's GS fixed, candidate GSs at"
                        f" the neighbouring zones' centroids ({candidates}) with as many radios",
                        "ground_stations": sites,
                    }
                )
    return documents
