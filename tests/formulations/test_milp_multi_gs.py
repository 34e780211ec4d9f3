"""The multi-sink MILP's seeds and ``lambda`` floor respect what several GSs add (issue 16).

- A seed caps the relays only through its *cost* (relays plus ``gs_cost`` per candidate GS):
  capping by the relays of the seed with the fewest relays cut off cheaper configurations
  with more relays and fewer GSs, and the MILP then claimed a worse optimum.
- The budget variant's ``lambda`` floor holds for every valid configuration, also when an
  uplink, not a radio, limits ``lambda``: with 2 Mbps uplinks the best ``lambda`` is about
  0.003, below the radio-only floor.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import skyhaul_opt as sk
from skyhaul_opt.formulations.milp import seed_cost
from skyhaul_opt.instance import instance_from_document

ROOT = Path(__file__).resolve().parents[2]
SMALL_MULTI = ROOT / "instances" / "small-multi" / "small-multi-a2-g2-00.json"
TWO_CLUSTERS = ROOT / "instances" / "multi-gs" / "two-clusters.json"


def test_a_seed_caps_the_relays_by_its_cost_not_its_relay_count():
    """At gs_cost 14 the MILP is no worse than the cheaper seed (it used to stop at 16).

    Seeds: 2 relays and a candidate GS (cost 16), and 11 relays alone (cost 11).
    """
    instance = sk.read_instance(SMALL_MULTI)
    with_gs = sk.solve(instance, "two-step-assign", 1.0)
    alone = sk.solve(instance, "two-step-assign", 1.0, gs_cost=14)
    costs = [seed_cost(instance, r.configuration, 14) for r in (with_gs, alone)]
    assert with_gs.relays < alone.relays and costs[0] > costs[1]  # the case is what it claims
    result = sk.solve(
        instance,
        "milp",
        1.0,
        gs_cost=14,
        seeds=(with_gs.configuration, alone.configuration),
        auto_seed=False,
        time_limit=3,
        threads=1,
    )
    assert result.feasible and result.report.feasible
    assert seed_cost(instance, result.configuration, 14) <= costs[1]
    assert result.to_solution().statistics["relay_limit"] >= alone.relays


def test_the_budget_variant_finds_lambda_below_the_radio_floor_when_uplinks_limit_it():
    """Both GSs with 2 Mbps uplinks, no relay: lambda = 2 / 600, found and verified."""
    document = json.loads(TWO_CLUSTERS.read_text())
    for site in document["ground_stations"]:
        site["uplink_mbps"] = 2
    instance = instance_from_document(document, source="two-clusters-2mbps.json")
    result = sk.solve(instance, "milp", budget=0, time_limit=20, threads=1)
    assert result.feasible and result.report.feasible
    assert result.lam == pytest.approx(2 / 600, rel=1e-6)
