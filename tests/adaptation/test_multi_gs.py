"""The adaptation loop on several GSs: a GS site going down is an event, and the loop re-plans.

Every file in ``tests/data/broken_multi_gs_scenarios/`` is ``instances/scenarios/gs-outage.json``
with exactly one defect, named after it and stated in its ``description``. The replay of
``gs-outage.json`` is checked through the verifier at the instance of each moment.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

import skyhaul_opt as sk
from skyhaul_opt.adaptation.read import read_scenario
from skyhaul_opt.adaptation.replay import replay
from skyhaul_opt.adaptation.world import instance_at, planning_instance
from skyhaul_opt.errors import InputError

ROOT = Path(__file__).resolve().parents[2]
OUTAGE = ROOT / "instances" / "scenarios" / "gs-outage.json"
BROKEN = ROOT / "tests" / "data" / "broken_multi_gs_scenarios"

EXPECTED = {  # file -> (field path, fragment of the problem)
    "gs-outage-of-unknown-site.json": (
        "gs_outages[0].gs",
        'unknown GS site "GS-NORTH" (the instance has GS, GS-EAST)',
    ),
    "gs-outage-twice.json": ("gs_outages[1].gs", '"GS-EAST" is already down'),
    "gs-outages-of-every-site.json": (
        "gs_outages",
        "every GS site (GS, GS-EAST) would be down: leave at least one",
    ),
    "gs-outages-out-of-order.json": ("gs_outages[1].t_s", "must not be before gs_outages[0]"),
    "gs-outage-after-duration.json": ("gs_outages[0].t_s", "must be <= duration_s (1200)"),
    "gs-outage-on-a-one-gs-instance.json": (
        "gs_outages",
        "needs an instance with ground_stations",
    ),
    "waypoint-inside-a-candidate-gs-safety-distance.json": (
        "tracks.B1[1]",
        "5.00 m from ground station GS-EAST, closer than the safety distance 10 m",
    ),
    "leg-through-a-candidate-gs.json": (
        "tracks.B1[1]",
        "the leg from waypoint 0 passes 0.00 m from ground station GS-EAST",
    ),
}


def test_every_broken_file_is_listed():
    """The folder and the table name the same files."""
    assert sorted(p.name for p in BROKEN.glob("*.json")) == sorted(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_a_broken_multi_gs_scenario_is_one_error_naming_file_field_and_problem(name):
    """Each defect is one InputError on the scenario file, its field path and the problem."""
    path, fragment = EXPECTED[name]
    with pytest.raises(InputError) as caught:
        read_scenario(BROKEN / name)
    assert caught.value.source == name
    assert caught.value.path == path
    assert fragment in caught.value.problem


def test_a_down_site_stays_with_no_uplink_and_a_re_plan_never_sees_it():
    """At 60 s GS-EAST is a candidate with uplink 0; the planning instance has GS alone."""
    scenario = read_scenario(OUTAGE)
    before, after = instance_at(scenario, 59.0), instance_at(scenario, 60.0)
    assert before.sites == scenario.instance.sites
    east = after.site_index["GS-EAST"]
    assert east.uplink == 0.0 and not east.fixed
    assert [s.id for s in planning_instance(after).sites] == ["GS"]
    assert planning_instance(before) is before


def test_sessions_through_a_down_gs_carry_nothing():
    """Both GSs in use when GS-EAST goes down: B1 and B2 at 0, A1 and A2 untouched.

    At target 0 the placements are still accepted (the replay's check); at target 1 the
    verifier says the uplink is down.
    """
    scenario = read_scenario(OUTAGE)
    both = sk.solve(planning_instance(instance_at(scenario, 0.0)), "two-step-assign")
    now = instance_at(scenario, 60.0)
    report = sk.verify(now, both.configuration, target=0.0)
    assert report.feasible and report.lam == 0.0
    throughput = {s.id: s.throughput for s in report.sessions}
    assert throughput == {"A1": 300.0, "A2": 300.0, "B1": 0.0, "B2": 0.0}
    strict = sk.verify(now, both.configuration)
    assert any("GS-EAST's uplink is down" in reason for reason in strict.reasons)


@pytest.fixture(scope="module")
def outage_run():
    """The replay of gs-outage.json with two-step-assign (its controller's method)."""
    scenario = read_scenario(OUTAGE)
    return scenario, replay(scenario, "two-step-assign")


def test_the_outage_triggers_a_re_plan_without_the_down_site(outage_run):
    """One event at 60 s, "GS-EAST down": a re-plan on GS alone, GS-EAST's UAV lands."""
    scenario, run = outage_run
    (event,) = run.events
    assert (event.t_s, event.trigger, event.action) == (60.0, "GS-EAST down", "re-plan")
    first, second = run.configurations
    assert {g.id for g in first.ground_stations} == {"GS", "GS-EAST"}
    assert [g.id for g in second.ground_stations] == ["GS"]
    report = sk.verify(instance_at(scenario, 60.0), second)
    assert report.feasible and report.lam == 1.0
    ((_, plan),) = run.plans
    east = next(v for v in plan.moves.moves if v.from_id == "GS-EAST")
    assert east.to_id is None  # it lands at its site
    assert not plan.safety.violations


def test_service_drops_at_the_outage_and_is_back_after_the_migration(outage_run):
    """Before 60 s every session is served; after the migration and re-association, again."""
    _, run = outage_run
    (event,) = run.events
    served = [s for s in run.samples if s.t_s < 60.0]
    assert served and all(s.lam == 1.0 for s in served)
    cut = next(s for s in run.samples if s.t_s == 60.0)
    assert cut.throughput["B1"] == 0.0 and cut.throughput["B2"] == 0.0
    back = [s for s in run.samples if s.t_s > 60.0 + event.makespan_s + 3.0 + 1e-9]
    assert back and all(s.lam == 1.0 and s.relays_aloft == 27 for s in back)


def test_a_method_for_one_gs_is_refused_on_a_multi_gs_scenario():
    """``replay`` with min-drone on gs-outage.json: an InputError on ground_stations."""
    scenario = read_scenario(OUTAGE)
    with pytest.raises(InputError, match="ground_stations") as caught:
        replay(scenario, "min-drone")
    assert 'method "min-drone" plans for one ground station' in caught.value.problem


def test_single_gs_scenarios_read_as_before():
    """exp1 has no outage and its one GS: ``sites_down`` is empty at every time."""
    scenario = read_scenario(ROOT / "instances" / "scenarios" / "exp1.json")
    assert scenario.gs_outages == () and scenario.sites_down(1e9) == frozenset()
    assert instance_at(scenario, 0.0) == dataclasses.replace(
        scenario.instance, name=instance_at(scenario, 0.0).name
    )
