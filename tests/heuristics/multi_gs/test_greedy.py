"""two-step-assign: greedy GS choice, each application to one GS, two-step per GS.

Every comparison goes through the verifier (``sk.solve`` verifies what it returns, and the
tests re-verify on the instance).
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import skyhaul_opt as sk
from skyhaul_opt.instance.build import instance_from_document

ROOT = Path(__file__).resolve().parents[3]
TWO_CLUSTERS = ROOT / "instances" / "multi-gs" / "two-clusters.json"


def document():
    """The two-cluster instance's document, to modify."""
    return json.loads(TWO_CLUSTERS.read_text())


def relays(instance, configuration):
    """The relay count of a configuration the verifier accepts at lambda 1."""
    report = sk.verify(instance, configuration)
    assert report.feasible, report.reasons
    return report.relay_count


def only_site(doc, site_id):
    """The document with one site left, made fixed."""
    doc = copy.deepcopy(doc)
    doc["ground_stations"] = [
        {**s, "fixed": True} for s in doc["ground_stations"] if s["id"] == site_id
    ]
    return doc


@pytest.fixture(scope="module")
def clusters():
    """The two-cluster instance and its two-step-assign result."""
    instance = sk.read_instance(TWO_CLUSTERS)
    return instance, sk.solve(instance, "two-step-assign")


def test_two_far_clusters_use_both_gss_and_fewer_relays_than_any_single_gs(clusters):
    """Both GSs, 0 relays; GS alone needs a 3 km chain, GS-EAST alone is short of uplink.

    GS-EAST's 1 Gbps uplink cannot carry all four 300 Mbps sessions, so the best single-GS
    solution is GS alone, verified, with many relays.
    """
    instance, result = clusters
    assert result.feasible and result.status == sk.Status.FEASIBLE
    both = relays(instance, result.configuration)
    assert [g.id for g in result.configuration.ground_stations] == ["GS", "GS-EAST"]
    west = instance_from_document(only_site(document(), "GS"))
    single = relays(west, sk.solve(west, "two-step-assign").configuration)
    assert both < single, (both, single)
    east = instance_from_document(only_site(document(), "GS-EAST"))
    refused = sk.solve(east, "two-step-assign")
    assert refused.status == sk.Status.NO_SOLUTION and refused.configuration is None
    assert "no assignment fits the GS capacities" in refused.message
    statistics = result.statistics.record
    assert statistics["sites_used"] == ["GS", "GS-EAST"]
    assert statistics["iterations"][-1]["added"] == "GS-EAST"
    assert statistics["assignment"] == {"A1": "GS", "A2": "GS", "B1": "GS-EAST", "B2": "GS-EAST"}


def test_a_costly_candidate_is_not_worth_its_relays(clusters):
    """With gs_cost above the relays it saves, GS-EAST stays unused; the trial is recorded."""
    instance, result = clusters
    alone = sk.solve(instance, "two-step-assign", gs_cost=1000.0)
    assert [g.id for g in alone.configuration.ground_stations] == ["GS"]
    tried = alone.statistics.record["iterations"][-1]["tried"]
    assert tried == [{"sites": ["GS", "GS-EAST"], "relays": result.relays}]
    assert relays(instance, alone.configuration) > result.relays


def test_an_uplink_too_small_for_its_cluster_sends_an_application_elsewhere():
    """GS-EAST's uplink 450 Mbps < its cluster's 600: one eastern application goes to GS."""
    doc = document()
    doc["ground_stations"][1]["uplink_mbps"] = 450
    instance = instance_from_document(doc)
    result = sk.solve(instance, "two-step-assign")
    assignment = result.statistics.record["assignment"]
    assert sorted(a for a, g in assignment.items() if g == "GS-EAST") in (["B1"], ["B2"])
    (uplink,) = sk.verify(instance, result.configuration).uplinks
    assert uplink.carried <= 450 and result.feasible


def test_on_a_single_gs_instance_it_is_two_step(paper_instances):
    """exp1-far and exp3-after: the same relay count as two-step, through the verifier."""
    for name in ("exp1-far", "exp3-after"):
        instance = paper_instances[name]
        assign = sk.solve(instance, "two-step-assign").configuration
        plain = sk.solve(instance, "two-step").configuration
        assert relays(instance, assign) == relays(instance, plain), name


def small_pair(gap: float, names=("GS", "G2"), order=(0, 1)):
    """Two sites ``gap`` m apart on the x axis, one 300 Mbps application 150 m from each."""
    sites = [
        {"id": names[0], "x": 0, "y": 0, "radios": 3, "fixed": True},
        {"id": names[1], "x": gap, "y": 0, "radios": 3},
    ]
    return {
        "name": "pair",
        "radio_profile": "wap60g-paper",
        "ground_stations": [sites[i] for i in order],
        "relays": {"radios": 3},
        "applications": [
            {"id": "A", "x": 0, "y": 150, "demand_mbps": 300},
            {"id": "B", "x": gap, "y": 150, "demand_mbps": 300},
        ],
    }


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    names=st.sampled_from([("GS", "G2"), ("north", "south"), ("Z", "Y1")]),
    reverse=st.booleans(),
)
def test_relabelling_or_reordering_the_sites_changes_no_relay_count(names, reverse):
    """Site ids and list order do not change the verified relay count (here 0, both used)."""
    base = instance_from_document(small_pair(1200.0))
    expected = relays(base, sk.solve(base, "two-step-assign").configuration)
    order = (1, 0) if reverse else (0, 1)
    moved = instance_from_document(small_pair(1200.0, names, order))
    assert relays(moved, sk.solve(moved, "two-step-assign").configuration) == expected


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(far=st.floats(20_000.0, 90_000.0), bearing=st.sampled_from([(1, 0), (0, -1), (-1, 1)]))
def test_an_unused_far_away_candidate_never_makes_it_worse(far, bearing):
    """A candidate tens of km away, out of everyone's reach: the same relays as without it."""
    doc = small_pair(1200.0)
    without = instance_from_document(doc)
    expected = relays(without, sk.solve(without, "two-step-assign").configuration)
    dx, dy = bearing
    doc["ground_stations"].append(
        {"id": "FAR", "x": dx * far / 1.5, "y": dy * far / 1.5, "radios": 2}
    )
    with_far = instance_from_document(doc)
    result = sk.solve(with_far, "two-step-assign")
    assert relays(with_far, result.configuration) <= expected
    assert "FAR" not in result.statistics.record["sites_used"]
