"""Chain repair and the surplus trigger: local rebuilds that leave the rest of the fleet alone.

The repairs are judged only through the verifier (at the instance of the moment) and the
migration plans through their safety check and their moves.
"""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path

import pytest

from skyhaul_opt.adaptation import controller
from skyhaul_opt.adaptation.chain_repair import chain_repair
from skyhaul_opt.adaptation.controller import LoopState, Observation, decide
from skyhaul_opt.adaptation.outage import migration_outage
from skyhaul_opt.adaptation.params import ControllerParams
from skyhaul_opt.adaptation.read import read_scenario
from skyhaul_opt.adaptation.replay import replay
from skyhaul_opt.adaptation.world import instance_at, with_applications_at
from skyhaul_opt.instance import read_instance
from skyhaul_opt.solving import solve
from skyhaul_opt.verifier import verify

SMALL = Path(__file__).resolve().parents[2] / "instances" / "small"
TWO_APPS = {
    "name": "two-apps",
    "radio_profile": "wap60g-paper",
    "ground_station": {"radios": 2, "offsets_deg": [0, 180]},
    "relays": {"radios": 2, "offsets_deg": [0, 180]},
    "applications": [
        {"id": "A0", "r": 300, "theta_deg": 90, "demand_mbps": 300},
        {"id": "A1", "r": 550, "theta_deg": 270, "demand_mbps": 300},
    ],
}


def _point(t: float, r: float, theta: float) -> dict:
    return {"t_s": t, "r_m": r, "theta_deg": theta}


def _out(controller: dict | None = None) -> dict:
    """A0 flies out from 300 to 450 m (beyond its direct reach); A1, 550 m away, hovers."""
    return {
        "name": "out",
        "instance": copy.deepcopy(TWO_APPS),
        "duration_s": 200,
        "tracks": {"A0": [_point(0, 300, 90), _point(10, 300, 90), _point(40, 450, 90)]},
        "controller": controller or {},
    }


def _xy(configuration, node: str) -> tuple[float, float]:
    pose = configuration.nodes[node]
    return (pose.x, pose.y)


def test_a_moved_application_gets_a_new_chain_and_the_others_stay_in_place():
    """A0 out of reach: a chain repair (no full re-plan) gives it a relay; A1's relay stays.

    The only relay that flies is the one launched for A0; A1's relay is matched to itself (a
    zero-length move), and A1 delivers its demand at every moment (nothing on its path turns);
    the repaired configuration serves both sessions in full.
    """
    run = replay(read_scenario(_out()), "two-step")
    assert [e.action for e in run.events] == ["chain repair"], [e.note for e in run.events]
    ((_, plan),) = run.plans
    flown = [m for m in plan.moves.relay_moves if m.length > 1e-9]
    assert len(flown) == 1 and flown[0].from_id is None  # launched from the depot
    before, after = run.configurations
    a1_before = {_xy(before, n) for n in before.path("A1") if n.startswith("R")}
    a1_after = {_xy(after, n) for n in after.path("A1") if n.startswith("R")}
    assert a1_before == a1_after
    assert all(sample.throughput["A1"] >= 300.0 - 1e-6 for sample in run.samples)
    assert run.samples[-1].lam == pytest.approx(1.0)


def test_a_relay_the_repair_keeps_is_not_swapped_for_a_shorter_bottleneck():
    """A0 flies to A1's side; M2BM alone would send A0's old relay to A1's relay's place.

    With the kept relays matched to themselves, A1's relay does not move and only A0's
    sessions are cut off during the migration.
    """
    instance = copy.deepcopy(TWO_APPS)
    instance["applications"][0].update(r=450, demand_mbps=100)
    instance["applications"][1].update(demand_mbps=100)
    document = {
        "name": "swap",
        "instance": instance,
        "duration_s": 1000,
        "tracks": {"A0": [_point(0, 450, 90), _point(900, 600, 275)]},
    }
    scenario = read_scenario(document)
    start = solve(instance_at(scenario, 0.0), "two-step").configuration
    now = instance_at(scenario, 900.0)
    current = with_applications_at(start, now)
    repaired = chain_repair(now, current, ["A0"], 1.0, 1.0)
    assert repaired is not None
    configuration, report, plan = repaired
    assert report.feasible and report.lam == pytest.approx(1.0)
    a1_relays = [n for n in current.path("A1") if n.startswith("R")]
    assert a1_relays and a1_relays == [n for n in configuration.path("A1") if n.startswith("R")]
    kept = {m.from_id: m for m in plan.moves.relay_moves if m.from_id in a1_relays}
    assert all(m.to_id == m.from_id and m.length == 0.0 for m in kept.values())
    assert migration_outage(current, configuration, plan) == {"A0"}


def test_without_chain_repair_the_loop_re_plans_in_full():
    """The paper's loop (``chain_repair: false``): the same move is answered by a re-plan."""
    run = replay(read_scenario(_out({"chain_repair": False})), "two-step")
    assert [e.action for e in run.events] == ["re-plan"]
    assert run.samples[-1].lam == pytest.approx(1.0)


def test_a_chain_repair_respects_the_fleet_limit():
    """With no relay to spare, A0's new chain cannot be built: the repair gives nothing."""
    document = _out()
    document["instance"]["relays"]["max_fleet"] = 1
    scenario = read_scenario(document)
    instance = instance_at(scenario, 60.0)
    start = solve(instance_at(scenario, 0.0), "two-step").configuration
    current = with_applications_at(start, instance)
    session_ids = [s.id for s in instance.sessions]
    assert chain_repair(instance, current, session_ids, 1.0, 1.0) is None
    roomy = dataclasses.replace(instance, max_relays=2)
    repaired = chain_repair(roomy, current, session_ids, 1.0, 1.0)
    assert repaired is not None and verify(roomy, repaired[0], target=1.0).feasible


def _surplus_observation():
    """small-a2-r3-02 with MaxCap's configuration aloft (more relays than two-step needs)."""
    instance = read_instance(SMALL / "small-a2-r3-02.json")
    maxcap = solve(instance, "maxcap").configuration
    fewest = len(solve(instance, "two-step").configuration.relays)
    report = verify(instance, maxcap, target=0.0)
    return Observation(0.0, instance, maxcap, report), fewest


def test_the_surplus_trigger_gives_relays_back():
    """Relays aloft well above the last full re-plan's count: a re-plan gives some back.

    It is adopted with fewer relays at no lower lambda; with the reference at the count aloft,
    or without chain repairs (the paper's loop), nothing happens.
    """
    observation, fewest = _surplus_observation()
    aloft = len(observation.configuration.relays)
    assert aloft >= fewest + 2  # the premise: MaxCap uses at least two relays more
    params = ControllerParams()
    decision = decide(LoopState(reference=fewest), observation, params)
    assert decision.action == "re-plan" and "relays aloft" in (decision.trigger or "")
    assert decision.configuration is not None and len(decision.configuration.relays) < aloft
    assert decision.report is not None and decision.report.lam >= observation.report.lam - 1e-9
    assert decision.state.reference == len(decision.configuration.relays)
    assert decide(LoopState(reference=aloft), observation, params).action == "none"
    paper = dataclasses.replace(params, chain_repair=False)
    assert decide(LoopState(reference=fewest), observation, paper).action == "none"


def test_the_surplus_trigger_waits_while_a_session_is_under_th_a():
    """A session under Th_a, still inside its debounce: no surplus re-plan (no bypass)."""
    observation, fewest = _surplus_observation()
    heavy = observation.instance.applications[0]
    applications = (
        dataclasses.replace(heavy, demand=heavy.demand * 3),
        *observation.instance.applications[1:],
    )
    instance = dataclasses.replace(observation.instance, applications=applications)
    report = verify(instance, observation.configuration, target=0.0)
    assert min(s.satisfaction for s in report.sessions) < 0.75  # the premise
    loaded = dataclasses.replace(observation, instance=instance, report=report)
    decision = decide(LoopState(reference=fewest), loaded, ControllerParams())
    assert decision.action == "wait"


def test_a_refused_surplus_re_plan_is_retried_later(monkeypatch):
    """No safe migration for the surplus re-plan: kept, and tried again after the retry time.

    The reference stays: a refusal says nothing about what a re-plan would need.
    """
    observation, fewest = _surplus_observation()
    calls = []

    def refuse(observation, params):
        calls.append(observation.t_s)
        return "no safe migration: (test)"

    monkeypatch.setattr(controller, "full_replan", refuse)
    params = ControllerParams()
    first = decide(LoopState(reference=fewest), observation, params)
    assert first.action == "keep" and first.state.reference == fewest
    soon = dataclasses.replace(observation, t_s=30.0)
    assert decide(first.state, soon, params).action == "none"
    later = dataclasses.replace(observation, t_s=controller.RETRY_S + 1.0)
    assert decide(first.state, later, params).action == "keep"
    assert calls == [0.0, controller.RETRY_S + 1.0]


def test_min_drone_gets_no_chain_repair():
    """MinDrone places no relay: its replay never repairs a chain, and no relay flies."""
    document = _out()
    document["instance"]["applications"][1]["r"] = 250  # within MinDrone's direct reach
    run = replay(read_scenario(document), "min-drone")
    assert run.events, "A0 flies out of reach: the loop must act"
    assert all(e.action != "chain repair" for e in run.events)
    assert all(s.relays_aloft == 0 for s in run.samples)
