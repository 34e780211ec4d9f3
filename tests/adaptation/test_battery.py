"""Battery relief (trigger (b)): a spare takes a tired relay's place, within the plan's time.

exp1-near needs one relay in our model; its battery lasts 6 minutes, so it falls under Th_e
(25 %) at 270 s.
"""

from __future__ import annotations

from pathlib import Path

from skyhaul_opt.adaptation.read import read_scenario
from skyhaul_opt.adaptation.replay import replay

ROOT = Path(__file__).resolve().parents[2]
EXP1_NEAR = str(ROOT / "instances" / "paper" / "exp1-near.json")


def _scenario(spares: int, duration: float = 600.0):
    document = {
        "name": "relief",
        "instance": EXP1_NEAR,
        "duration_s": duration,
        "battery": {"capacity_min": 6, "spares": spares},
    }
    return read_scenario(document)


def _longest_outage(run, session: str) -> float:
    """The longest stretch of time during which ``session`` carried nothing."""
    longest, since = 0.0, None
    for sample in run.samples:
        if sample.throughput[session] <= 0.0:
            since = sample.t_s if since is None else since
            longest = max(longest, sample.t_s - since)
        else:
            since = None
    return longest


def test_a_tired_relay_is_relieved_by_a_spare_within_the_plans_time():
    """A spare relieves the relay at the first tick under Th_e, within the plan's time.

    The battery reaches 25 % at 270 s; the relief starts at the next tick (275 s), nothing
    else moves, and no session is cut off longer than the relief's makespan plus the
    re-association time.
    """
    scenario = _scenario(spares=1)
    run = replay(scenario, "two-step")
    reliefs = [e for e in run.events if e.action == "relief"]
    assert [e.t_s for e in reliefs] == [275.0], [(e.t_s, e.action, e.note) for e in run.events]
    relief = reliefs[0]
    ((k, plan),) = run.plans
    assert k == relief.configuration
    moving = sorted(m.vehicle for m in plan.moves.moves if m.moves)
    assert moving == ["R1", "new-R1"]  # the tired relay home, the spare to its place
    allowed = relief.makespan_s + scenario.controller.reassociation_s
    for session in run.samples[0].throughput:
        assert 0 < _longest_outage(run, session) <= allowed
    assert run.samples[-1].lam == run.samples[0].lam  # served again, as before


def test_without_a_spare_the_loop_says_so_and_replaces_the_relay_when_it_lands():
    """Without a spare the loop says so, and replaces the relay when its battery is spent.

    The relay then lands (counted as lost) and the loop re-plans with a relay from the depot.
    """
    run = replay(_scenario(spares=0), "two-step")
    actions = [(e.action, e.note) for e in run.events]
    assert ("keep", "no charged spare at the depot") in actions
    landed = next(e for e in run.events if "battery empty" in e.trigger)
    assert landed.action == "re-plan" and landed.t_s >= 360.0
    assert run.samples[-1].lam == run.samples[0].lam
