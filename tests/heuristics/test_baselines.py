"""Steiner-MST and MaxCap: the constructions the paper compares against."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from skyhaul_opt import solve
from skyhaul_opt.errors import NoSolutionError
from skyhaul_opt.heuristics.maxcap import solve_maxcap
from skyhaul_opt.heuristics.steiner_mst import mst_relay_count, solve_steiner_mst, spanning_tree
from skyhaul_opt.heuristics.two_step import solve_two_step
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.verifier import verify


def test_spanning_tree_and_the_papers_relay_count_by_hand():
    """GS-(0,500)-(0,900): MST chains them; 500/400 and 400/400 give 1 + 0 relays."""
    points = np.array([[0.0, 0.0], [0.0, 500.0], [0.0, 900.0]])
    parent = spanning_tree(points)
    assert list(parent) == [-1, 0, 1]
    assert mst_relay_count(points, parent, 400.0) == 1
    assert mst_relay_count(points, parent, 200.0) == 2 + 1


def _instance(apps, relays=3, gs="unlimited"):
    return instance_from_document(
        {
            "name": "baseline",
            "radio_profile": "wap60g-paper",
            "ground_station": {"radios": gs},
            "relays": {"radios": relays},
            "applications": [
                {"id": f"A{k}", "x": x, "y": y, "demand_mbps": d}
                for k, (x, y, d) in enumerate(apps)
            ],
        }
    )


def test_steiner_mst_routes_follow_the_tree_through_hub_relays():
    """An app behind another app is reached through a relay beside the nearer app."""
    instance = _instance([(0.0, 300.0, 200.0), (0.0, 600.0, 200.0)])
    out = solve_steiner_mst(instance)
    report = verify(instance, out.configuration, 0.0)
    assert report.feasible
    assert out.statistics["hub_relays"] == 1
    far_path = out.configuration.path("A1")
    hub = out.configuration.path("A0")[1]  # A0 links to its hub, which carries A1 too
    assert hub in far_path
    assert "A0" not in far_path[1:-1]  # applications never relay


def test_steiner_mst_ignores_demands_so_lambda_is_what_it_is():
    """Demands do not change Steiner-MST's relays; lambda falls as demand grows."""
    light = _instance([(0.0, 600.0, 100.0), (300.0, 500.0, 100.0)])
    heavy = _instance([(0.0, 600.0, 900.0), (300.0, 500.0, 900.0)])
    a, b = solve_steiner_mst(light), solve_steiner_mst(heavy)
    assert a.configuration.relay_count == b.configuration.relay_count
    assert verify(heavy, b.configuration, 0.0).lam < verify(light, a.configuration, 0.0).lam


def test_maxcap_equals_air_part_with_an_unlimited_gs():
    """With a radio per GS link, sizing chains in isolation is the radial step itself."""
    instance = _instance([(0.0, 600.0, 300.0), (500.0, 200.0, 700.0), (-400.0, -300.0, 200.0)])
    maxcap = solve_maxcap(instance)
    air = solve_two_step(instance, contract=False)
    assert maxcap.configuration.relay_count == air.configuration.relay_count


def test_maxcap_splits_a_shared_gs_radio_in_proportion_to_demand():
    """Two apps on one GS radio: each first hop carries both demands (600 Mbps)."""
    instance = _instance([(0.0, 500.0, 300.0), (80.0, 500.0, 300.0)], relays=2, gs=2)
    out = solve_maxcap(instance)
    report = verify(instance, out.configuration, 1.0)
    assert report.feasible
    first_hops = [link for link in report.links if "GS" in (link.u, link.v)]
    assert all(link.capacity >= 600.0 - 1e-6 for link in first_hops)
    assert math.isfinite(out.statistics["gs_yaw_deg"])


def test_maxcap_uses_at_least_as_many_relays_as_air_part_with_a_shared_gs():
    """Air-Part optimizes the GS split and yaw; MaxCap does not."""
    rng = np.random.default_rng(3)
    compared = 0
    for _ in range(10):
        apps = [
            (float(r * math.cos(t)), float(r * math.sin(t)), float(d))
            for r, t, d in zip(
                rng.uniform(200, 600, 3),
                rng.uniform(0, 2 * math.pi, 3),
                rng.uniform(100, 300, 3),
                strict=True,
            )
        ]
        instance = _instance(apps, relays=2, gs=2)
        try:
            air = solve_two_step(instance, contract=False, yaw_step_deg=5.0)
        except NoSolutionError:  # an infeasible random draw says nothing here
            continue
        maxcap = solve_maxcap(instance, yaw_step_deg=5.0)
        assert maxcap.configuration.relay_count >= air.configuration.relay_count
        assert verify(instance, maxcap.configuration, 1.0).feasible
        compared += 1
    assert compared >= 8  # 10 of the 10 draws today: the comparison is not vacuous


@pytest.mark.parametrize("hop", [150.0, 400.0])
def test_steiner_mst_max_hop_parameter(hop):
    """A shorter maximum hop inserts more relays on long edges."""
    instance = _instance([(0.0, 800.0, 200.0)])
    out = solve_steiner_mst(instance, max_hop_m=hop)
    assert out.statistics["mst_relays"] == math.ceil(800.0 / hop) - 1


def test_steiner_mst_keeps_relays_of_meeting_edges_apart():
    """Short hops put relays of two tree edges 8 m apart near a hub; they are moved apart.

    Found by ``benchmarks/steiner_hop_sweep.py`` (100 m hops, a 20-application zone): the
    verifier used to reject the tree for relays closer than the safety distance.
    """
    from pathlib import Path

    from skyhaul_opt.instance import read_instance

    path = Path(__file__).resolve().parents[2] / "instances/paradise/paradise-z02-t05-a20.json"
    instance = read_instance(path)
    result = solve(instance, "steiner-mst", max_hop_m=100.0)
    assert result.feasible, result.message
    assert result.report.feasible
    nodes = list(result.configuration.nodes.values())
    gaps = [math.dist((a.x, a.y), (b.x, b.y)) for a, b in itertools.combinations(nodes, 2)]
    assert min(gaps) >= instance.flight.safety_distance
