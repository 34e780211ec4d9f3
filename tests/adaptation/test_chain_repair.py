"""Chain repair and the surplus trigger: local rebuilds that leave the rest of the fleet alone.

The repairs are judged only through the verifier (at the instance of the moment) and the
migration plans through their safety check and their moves.
"""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path

import pytest

from skyhaul_opt.adaptation.chain_repair import chain_repair
from skyhaul_opt.adaptation.controller import LoopState, Observation, decide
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
    zero-length move); the repaired configuration serves both sessions in full.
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
    assert run.samples[-1].lam == pytest.approx(1.0)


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


def test_min_drone_gets_no_chain_repair():
    """MinDrone places no relay: its replay never repairs a chain, and no relay flies."""
    document = _out()
    document["instance"]["applications"][1]["r"] = 250  # within MinDrone's direct reach
    run = replay(read_scenario(document), "min-drone")
    assert run.events, "A0 flies out of reach: the loop must act"
    assert all(e.action != "chain repair" for e in run.events)
    assert all(s.relays_aloft == 0 for s in run.samples)
