"""two-step on several GSs: the paper's greedy choice of GSs, equal split and joint contraction.

Every configuration is checked by the verifier (``sk.solve`` verifies what it returns; the
tests verify again on the instance).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import skyhaul_opt as sk
from skyhaul_opt.errors import InputError
from skyhaul_opt.instance.build import instance_from_document

ROOT = Path(__file__).resolve().parents[3]
TWIN = ROOT / "instances" / "multi-gs" / "twin-uplinks.json"
TWO_CLUSTERS = ROOT / "instances" / "multi-gs" / "two-clusters.json"


def verified_relays(instance, configuration) -> int:
    """The relay count of a configuration the verifier accepts at lambda 1."""
    report = sk.verify(instance, configuration)
    assert report.feasible, report.reasons
    return report.relay_count


@pytest.fixture(scope="module")
def twin():
    """The twin-uplinks instance and two-step's result on it."""
    instance = sk.read_instance(TWIN)
    return instance, sk.solve(instance, "two-step")


def test_an_uplink_short_gs_gets_a_twin_and_every_session_splits_equally(twin):
    """GS alone reaches lambda 500/600; adding GS-B, each session goes half to each GS."""
    instance, result = twin
    configuration = result.configuration
    assert [g.id for g in configuration.ground_stations] == ["GS", "GS-B"]
    verified_relays(instance, configuration)
    for session in instance.sessions:
        shares = configuration.routes[session.id]
        assert sorted(s.path[-1] for s in shares) == ["GS", "GS-B"]
        assert [s.fraction for s in shares] == [0.5, 0.5]
    report = sk.verify(instance, configuration)
    assert all(u.utilization <= 1 + 1e-9 for u in report.uplinks)


def test_the_iterations_record_the_paper_rule(twin):
    """First GS alone (short of uplink), then both candidates tried and GS-B added.

    GS-FAR lies the other way, so each application's first hops toward GS and GS-FAR do not
    fit in its one radio's beam: that equal split fails at the application, with utility 0.
    """
    _, result = twin
    statistics = result.solution.statistics
    first, second = statistics["iterations"]
    (alone,) = first["tried"]
    assert alone["sites"] == ["GS"] and not alone["met"]
    assert alone["lambda"] == pytest.approx(500 / 600)
    assert "uplink" in alone["failure"]
    assert second["added"] == "GS-B"
    by_sites = {tuple(t["sites"]): t for t in second["tried"]}
    near, far = by_sites[("GS", "GS-B")], by_sites[("GS", "GS-FAR")]
    assert near["met"] and near["drones"] == near["relays"] + 2
    assert near["utility"] == pytest.approx(1.0 / near["drones"])
    assert not far["met"] and far["utility"] == 0
    assert far["failure"].startswith("merged configuration: link A")
    assert statistics["sites_used"] == ["GS", "GS-B"] and statistics["equal_splits_verified"] == 1


def test_the_order_and_names_of_the_sites_change_no_relay_count(twin):
    """With the sites listed in reverse and the candidates renamed: the same relay count."""
    instance, result = twin
    relays = verified_relays(instance, result.configuration)
    doc = json.loads(TWIN.read_text())
    names = {"GS-B": "Z9", "GS-FAR": "A0"}
    doc["ground_stations"] = [
        {**s, "id": names.get(s["id"], s["id"])} for s in reversed(doc["ground_stations"])
    ]
    other = instance_from_document(doc, "<test>")
    solved = sk.solve(other, "two-step")
    assert verified_relays(other, solved.configuration) == relays
    assert sorted(g.id for g in solved.configuration.ground_stations) == ["GS", "Z9"]


def test_the_paper_rule_stops_at_a_gs_that_meets_the_demands_alone():
    """two-clusters: GS alone meets them over a 3 km chain, so no GS is added (the rule).

    (two-step-assign uses both GSs and no relay, ``test_greedy.py``.) With ``gs_stop="utility"``
    the equal split over both GSs is tried, and fails at A1, whose one radio cannot reach both
    ways.
    """
    instance = sk.read_instance(TWO_CLUSTERS)
    paper = sk.solve(instance, "two-step")
    assert [g.id for g in paper.configuration.ground_stations] == ["GS"]
    assert verified_relays(instance, paper.configuration) == 27
    assert paper.solution.statistics["sets_tried"] == 1
    utility = sk.solve(instance, "two-step", gs_stop="utility")
    assert verified_relays(instance, utility.configuration) == 27
    (tried,) = utility.solution.statistics["iterations"][1]["tried"]
    assert tried["sites"] == ["GS", "GS-EAST"] and tried["utility"] == 0
    assert tried["failure"].startswith("merged configuration: link A1-")


def test_a_relay_budget_is_refused_on_several_gss():
    """The paper's greedy minimizes relays: ``budget`` names ``ground_stations`` and milp."""
    instance = sk.read_instance(TWIN)
    with pytest.raises(InputError, match=r"ground_stations.*use method='milp'"):
        sk.solve(instance, "two-step", budget=3)


def test_single_gs_two_step_is_unchanged_by_the_multi_gs_option():
    """On one GS, ``gs_stop`` changes nothing: the same configuration either way."""
    instance = sk.read_instance(ROOT / "instances" / "paper" / "exp1-near.json")
    default = sk.solve(instance, "two-step")
    other = sk.solve(instance, "two-step", gs_stop="utility")
    assert default.configuration == other.configuration
    assert "gs_stop" not in default.solution.parameters


def test_when_no_set_meets_the_demands_the_highest_lambda_comes_back():
    """Uplinks of 200 Mbps each: both GSs carry 400 of 600 Mbps, lambda 2/3, target not met."""
    doc = json.loads(TWIN.read_text())
    doc["ground_stations"] = [{**s, "uplink_mbps": 200} for s in doc["ground_stations"][:2]]
    instance = instance_from_document(doc, "<test>")
    result = sk.solve(instance, "two-step")
    assert result.status == sk.Status.TARGET_NOT_MET
    assert [g.id for g in result.configuration.ground_stations] == ["GS", "GS-B"]
    report = sk.verify(instance, result.configuration, target=0.6666)
    assert report.feasible and report.lam == pytest.approx(2 / 3)


def test_a_set_beyond_the_work_limits_is_recorded_and_the_others_still_run():
    """With at most 10 estimated relays per site problem, GS-FAR's is refused, GS-B's is not.

    The result is the same; the refused set says why. With a limit no set fits, the run is
    refused as a whole (a WorkLimitError, exit 2 on the command line).
    """
    from skyhaul_opt.heuristics.multi_gs.paper_greedy import solve_paper_greedy
    from skyhaul_opt.workload import WorkLimitError, WorkLimits

    instance = sk.read_instance(TWIN)
    output = solve_paper_greedy(instance, limits=WorkLimits(max_estimated_relays=10))
    assert [g.id for g in output.configuration.ground_stations] == ["GS", "GS-B"]
    by_sites = {tuple(t["sites"]): t for t in output.statistics["iterations"][1]["tried"]}
    assert by_sites[("GS", "GS-FAR")]["failure"].startswith("beyond the work limits:")
    assert by_sites[("GS", "GS-B")]["met"]
    with pytest.raises(WorkLimitError):
        solve_paper_greedy(instance, limits=WorkLimits(max_estimated_relays=0.5))
