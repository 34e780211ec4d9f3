"""Solvers keep off the edges (issue 10.8): sector ties, threshold-edge links, hub placement.

Every test here failed before the margins (skyhaul_opt.margins) and the shared tie rule.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from skyhaul_opt import solve
from skyhaul_opt.configuration.model import Configuration, NodePose
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.margins import keeps_margins
from skyhaul_opt.verifier import verify

HALF_SECTOR_MARGIN_DEG = 0.5e-3  # half of SECTOR_MARGIN_RAD (1e-3 deg): what checks accept
HALF_CAPACITY_MARGIN = 0.05  # half of CAPACITY_MARGIN_MBPS (0.1 Mbps)

# three instances with an application within 2.5 safety distances of the GS: its hub relay
# (1.5 safety distances from it, towards the GS) used to land inside the GS safety distance
NEAR_GS = {
    "n15": (
        "unlimited",
        [(-117.07, 107.888, 503.0), (-17.491, 0.707, 877.3), (-1.367, -122.038, 454.2)],
    ),
    "n120": (3, [(-78.105, 67.022, 297.3), (-244.198, -101.203, 712.5), (4.338, 14.819, 579.0)]),
    "n136": (
        3,
        [
            (-251.152, 118.769, 286.9),
            (-13.4, -9.943, 279.9),
            (-9.107, 9.104, 319.3),
            (-81.817, 264.206, 394.1),
            (-134.222, -260.001, 228.6),
        ],
    ),
}


def _instance(name, gs_radios, apps, relay_radios=3):
    return instance_from_document(
        {
            "name": name,
            "radio_profile": "wap60g-paper",
            "ground_station": {"radios": gs_radios},
            "relays": {"radios": relay_radios},
            "applications": [
                {"id": f"A{k}", "x": x, "y": y, "demand_mbps": d}
                for k, (x, y, d) in enumerate(apps, start=1)
            ],
        }
    )


def _polar(radius, degrees, demand):
    return (
        radius * math.cos(math.radians(degrees)),
        radius * math.sin(math.radians(degrees)),
        demand,
    )


def _margins(instance, report, configuration):
    """Smallest (sector clearance in degrees, raw capacity - threshold) over the used links."""
    nodes = configuration.nodes
    sector, capacity = math.inf, math.inf
    for link in report.links:
        raw = float(
            instance.profile.raw(
                link.distance, math.degrees(link.alpha_u), math.degrees(link.alpha_v)
            )
        )
        capacity = min(capacity, raw - instance.profile.threshold)
        for this, other in ((link.u, link.v), (link.v, link.u)):
            if this in instance.application_index:
                continue
            layout = instance.ground_station if this == "GS" else instance.relay_radios
            if layout.unlimited:
                continue
            a, b = nodes[this], nodes[other]
            beta = math.atan2(b.y - a.y, b.x - a.x)
            gaps = sorted(
                abs(math.remainder(beta - a.yaw - o, 2 * math.pi)) for o in layout.offsets_array
            )
            clear = math.pi - gaps[0] if len(gaps) == 1 else 0.5 * (gaps[1] - gaps[0])
            sector = min(sector, math.degrees(clear))
    return sector, capacity


def _turned(configuration, node_id, degrees):
    """The configuration with one node's yaw changed by ``degrees``."""

    def pose(n):
        return NodePose(n.id, n.x, n.y, n.yaw + math.radians(degrees)) if n.id == node_id else n

    return Configuration(
        pose(configuration.ground_station),
        tuple(pose(r) for r in configuration.relays),
        configuration.applications,
        configuration.routes,
    )


@pytest.mark.parametrize("name", sorted(NEAR_GS))
def test_steiner_mst_keeps_hub_relays_out_of_the_gs_safety_distance(name):
    """An application close to the GS gets its hub turned aside: the instance now solves."""
    gs_radios, apps = NEAR_GS[name]
    instance = _instance(name, gs_radios, apps)
    result = solve(instance, "steiner-mst")
    assert result.feasible, result.message
    solution, report = result.solution, result.report
    assert report.feasible
    points = np.array([[n.x, n.y] for n in solution.configuration.nodes.values()])
    gaps = np.hypot(*(points[:, None, :] - points[None, :, :]).transpose(2, 0, 1))
    assert gaps[np.triu_indices(len(points), k=1)].min() >= instance.flight.safety_distance


@pytest.mark.parametrize("method", ["steiner-mst", "air-part", "two-step", "maxcap"])
def test_hops_at_the_aligned_range_keep_the_capacity_margin(method):
    """Hops keep 0.1 Mbps above the threshold on chains of whole aligned ranges.

    Applications at exactly 2 and 3 aligned ranges (800 and 1200 m): hops are not cut at
    max_range(threshold) = 400 m, where the raw capacity is 100 Mbps to rounding, but keep
    0.1 Mbps above it (checked at half of it); demands at the threshold make hops of
    max_range(demand) the same edge.
    """
    instance = _instance("range", "unlimited", [(800.0, 0.0, 100.0), (0.0, 1200.0, 100.0)], 2)
    result = solve(instance, method)
    assert result.feasible, result.message
    solution, report = result.solution, result.report
    _, capacity = _margins(instance, report, solution.configuration)
    assert capacity >= HALF_CAPACITY_MARGIN


TIES = [_polar(150.0, 0.0, 300.0), _polar(150.0, 60.0, 300.0), _polar(300.0, 120.0, 250.0)]


@pytest.mark.parametrize("method", ["steiner-mst", "min-drone", "air-part", "maxcap", "two-step"])
def test_neighbours_on_exact_ties_are_kept_off_the_sector_boundaries(method):
    """Neighbours 60 deg apart around a 3-radio GS are kept the sector margin off the boundaries.

    Yaws that serve one application on a boresight put another exactly on a boundary. Solvers
    keep every neighbour the sector margin away, so the verdict and lambda are the same at the
    GS yaw +- 1e-9 and +- 1e-6 deg (before, the exact optimum sat on the tie and the radio was
    decided by rounding).
    """
    instance = _instance("ties", 3, TIES)
    target = 0.0 if method in ("steiner-mst", "min-drone") else 1.0
    result = solve(instance, method, target_lambda=target)
    assert result.feasible, result.message
    solution, report = result.solution, result.report
    configuration = solution.configuration
    sector, _ = _margins(instance, report, configuration)
    assert sector >= HALF_SECTOR_MARGIN_DEG
    for change in (1e-9, -1e-9, 1e-6, -1e-6):
        moved = verify(instance, _turned(configuration, "GS", change), target=target)
        assert moved.feasible == report.feasible
        assert moved.lam == pytest.approx(report.lam, abs=1e-6)


@pytest.mark.parametrize("gs_radios", ["unlimited", 3])
@pytest.mark.parametrize("method", ["two-step", "air-part", "maxcap"])
def test_a_demand_equal_to_the_cap_gets_a_chain_that_keeps_its_verdict(method, gs_radios):
    """A 1000 Mbps session at a 1000 Mbps cap is carried, robustly.

    At the cap the clipped capacity is flat, so planning the radio full is no edge. A first
    form of the margins planned every GS radio to at most 1 - 1e-4 of its time, which left
    such a session without a chain (four paradise instances found no configuration).
    """
    instance = instance_from_document(
        {
            "name": "at-the-cap",
            "radio_profile": "wap60g-paper",
            "ground_station": {"radios": gs_radios},
            "relays": {"radios": 3},
            "applications": [
                {"id": "A", "x": 0.0, "y": 300.0, "demand_mbps": 1000.0},
                {"id": "B", "x": 250.0, "y": -80.0, "demand_mbps": 300.0},
            ],
        }
    )
    result = solve(instance, method)
    assert result.feasible, result.message
    solution, report = result.solution, result.report
    assert report.feasible and report.lam == pytest.approx(1.0)
    assert keeps_margins(instance, solution.configuration)
    # the session at the cap rides links whose raw capacity clears the cap by the margin
    cap_links = [link for link in report.links if "A" in link.sessions]
    raw = [
        instance.profile.raw(link.distance, math.degrees(link.alpha_u), math.degrees(link.alpha_v))
        for link in cap_links
    ]
    assert min(raw) >= 1000.0 + HALF_CAPACITY_MARGIN
