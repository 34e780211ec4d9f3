"""The replay of the adaptation loop: the paper's order of responses, the debounce, lost relays.

Each scenario is built in memory (``read_scenario`` of a dict, so every check of the reader
runs); the replays are compared only through what the verifier and the safety checker say.
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from skyhaul_opt.adaptation.read import read_scenario
from skyhaul_opt.adaptation.replay import replay
from skyhaul_opt.adaptation.world import instance_at
from skyhaul_opt.verifier import verify

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "instances" / "paper"
ONE_APP = {
    "name": "one-app",
    "radio_profile": "wap60g-paper",
    "ground_station": {"radios": 2, "offsets_deg": [0, 180]},
    "relays": {"radios": 2, "offsets_deg": [0, 180]},
    "applications": [{"id": "APP1", "r": 150, "theta_deg": 90, "demand_mbps": 450}],
}


def _point(t: float, r: float, theta: float) -> dict:
    return {"t_s": t, "r_m": r, "theta_deg": theta}


def _orbit(debounce: float = 10.0) -> dict:
    """APP1 slides from 90 to 30 deg at 150 m (a chord, 30 s at 5 m/s): only yaws must change."""
    return {
        "name": "orbit",
        "instance": copy.deepcopy(ONE_APP),
        "duration_s": 120,
        "tracks": {"APP1": [_point(0, 150, 90), _point(10, 150, 90), _point(40, 150, 30)]},
        "controller": {"debounce_s": debounce},
    }


def _adopted(run, scenario):
    """(time, configuration) of every configuration the replay adopted, the first at t = 0."""
    acted = ("re-plan", "chain repair", "yaw repair", "relief")
    times = [0.0] + [e.t_s for e in run.events if e.action in acted]
    return list(zip(times, run.configurations, strict=True))


def test_a_yaw_only_repair_is_used_when_it_suffices():
    """An application that moves around the GS at the same distance: the GS turns, no UAV moves.

    The repair is adopted without a migration plan (nothing flies), the routes stay, only yaws
    change, and the session is served in full afterwards.
    """
    run = replay(read_scenario(_orbit()), "two-step")
    actions = [e.action for e in run.events]
    assert actions == ["yaw repair"], [(e.action, e.note) for e in run.events]
    assert run.plans == []  # nothing flew
    first, last = run.configurations
    assert first.routes == last.routes
    assert [(r.x, r.y) for r in first.relays] == [(r.x, r.y) for r in last.relays]
    assert first.ground_station.yaw != last.ground_station.yaw
    assert run.samples[-1].lam == pytest.approx(1.0)


def _exp1(**controller) -> dict:
    """exp1's scenario document (its instance path made absolute), controller keys set."""
    path = ROOT / "instances" / "scenarios" / "exp1.json"
    document = json.loads(path.read_text())
    document["instance"] = str((path.parent / document["instance"]).resolve())
    document.setdefault("controller", {}).update(controller)
    return document


def test_a_full_replan_and_migration_when_yaws_do_not_suffice():
    """exp1 in the paper's loop: no yaw serves the moved applications: re-plan and migrate.

    Both applications move out to 360 m. The migration passes the safety check, and after it
    the sessions are served again.
    """
    run = replay(read_scenario(_exp1(chain_repair=False)), "two-step")
    replans = [e for e in run.events if e.action == "re-plan"]
    assert len(replans) == 1 and len(run.plans) == 1
    assert replans[0].relays_after > replans[0].relays_before
    before = next(s for s in run.samples if s.t_s == 100)
    assert run.samples[-1].aggregate >= 0.95 * before.aggregate


def test_the_debounce_delays_the_trigger():
    """With a 30 s debounce the loop acts at least 25 s (30 less one period) later than with 0."""
    at_once = replay(read_scenario(_orbit(debounce=0.0)), "two-step").events[0].t_s
    later = replay(read_scenario(_orbit(debounce=30.0)), "two-step").events[0].t_s
    assert later - at_once >= 30.0 - 5.0


def test_a_lost_relay_is_replaced():
    """exp1-far's relays hover; R1 is lost at 30 s: the loop re-plans at once and recovers."""
    document = {
        "name": "lost",
        "instance": str(PAPER / "exp1-far.json"),
        "duration_s": 240,
        "failures": [{"t_s": 30, "uav": "R1"}],
    }
    run = replay(read_scenario(document), "two-step")
    first = run.events[0]
    assert first.t_s == 30 and "R1 lost" in first.trigger and first.action == "re-plan"
    assert min(s.aggregate for s in run.samples if 30 <= s.t_s < 60) < 1.0  # cut off
    assert run.samples[-1].lam == pytest.approx(run.samples[0].lam)
    assert first.relays_after == first.relays_before + 1  # the lost one is replaced


@st.composite
def _scenarios(draw):
    """One or two applications at 120-400 m, each moving once at most 5 m/s."""
    count = draw(st.integers(1, 2))
    apps, tracks = [], {}
    for k in range(count):
        r = draw(st.floats(120.0, 400.0))
        theta = 90.0 * k + draw(st.floats(0.0, 60.0))
        apps.append({"id": f"A{k}", "r": r, "theta_deg": theta, "demand_mbps": 300.0})
        to_r = draw(st.floats(120.0, 400.0))
        to_theta = theta + draw(st.floats(-20.0, 20.0))
        start = draw(st.floats(5.0, 40.0))
        x0, y0 = r * math.cos(math.radians(theta)), r * math.sin(math.radians(theta))
        x1, y1 = to_r * math.cos(math.radians(to_theta)), to_r * math.sin(math.radians(to_theta))
        flight = math.hypot(x1 - x0, y1 - y0) / 4.0 + 1.0
        tracks[f"A{k}"] = [_point(0, r, theta), _point(start, r, theta)]
        tracks[f"A{k}"].append(_point(start + flight, to_r, to_theta))
    instance = dict(copy.deepcopy(ONE_APP), applications=apps)
    duration = max(p["t_s"] for track in tracks.values() for p in track) + 60.0
    return {"name": "random", "instance": instance, "duration_s": duration, "tracks": tracks}


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_scenarios())
def test_random_replays_are_verified_safe_monotone_and_deterministic(document):
    """Random scenarios replay verified, safe, monotone in time and deterministically.

    Time only moves forward, every adopted configuration passes the verifier at the time it is
    adopted (the migrations' safety check runs inside plan_migration, which raises on a
    violation), and the same scenario replays to the same timeline and events.
    """
    scenario = read_scenario(document)
    run = replay(scenario, "two-step")
    times = [s.t_s for s in run.samples]
    assert times == sorted(set(times)) and times[-1] == scenario.duration_s
    for t, configuration in _adopted(run, scenario):
        report = verify(instance_at(scenario, t), configuration, target=0.0)
        assert report.feasible, (t, report.reasons)
    again = replay(read_scenario(json.loads(json.dumps(document))), "two-step")
    assert again.samples == run.samples and again.events == run.events


def test_adopted_configurations_pass_the_verifier_on_exp3():
    """exp3: APP1 flies past the relay; nothing adopted puts a UAV too close to another."""
    scenario = read_scenario(ROOT / "instances" / "scenarios" / "exp3.json")
    run = replay(scenario, "two-step")
    for t, configuration in _adopted(run, scenario):
        report = verify(instance_at(scenario, t), configuration, target=0.0)
        assert report.feasible, (t, report.reasons)
    assert len(run.configurations) >= 2  # it did reconfigure


def test_a_relay_lost_during_a_migration_does_not_come_back():
    """exp1 repairs its chains at 150 s and migrates; R1 is lost at 200 s, mid-flight.

    R1's place in the configuration to come is empty when the migration ends, the loss is
    acted on (a re-plan), and R1's id never carries a session again before that re-plan.
    """
    document = json.loads((ROOT / "instances" / "scenarios" / "exp1.json").read_text())
    document["instance"] = str(PAPER / "exp1-near.json")
    document["failures"] = [{"t_s": 200, "uav": "R1"}]
    run = replay(read_scenario(document), "two-step")
    moved = run.events[0]
    assert moved.action == "chain repair" and moved.t_s < 200 < moved.t_s + moved.makespan_s
    later = [e for e in run.events if e.t_s > 200]
    assert later and "R1 lost" in later[0].trigger, [(e.t_s, e.trigger) for e in run.events]
    in_place = next(s for s in run.samples if s.t_s >= moved.t_s + moved.makespan_s)
    assert in_place.relays_aloft == moved.relays_after - 1


def test_a_session_cut_off_is_retried_not_abandoned():
    """A re-plan that finds nothing (fleet of 0 for a far application) is tried again later.

    After the keep, the application comes back within direct reach: the loop acts again
    (within the retry time) instead of waiting for a satisfaction that never comes.
    """
    instance = copy.deepcopy(ONE_APP)
    instance["relays"]["max_fleet"] = 0
    document = {
        "name": "retry",
        "instance": instance,
        "duration_s": 400,
        "tracks": {
            "APP1": [
                _point(0, 150, 90),
                _point(10, 150, 90),
                _point(120, 700, 90),
                _point(200, 700, 90),
                _point(310, 150, 90),
            ]
        },
    }
    run = replay(read_scenario(document), "two-step")
    assert any(e.action == "keep" for e in run.events)
    assert run.samples[-1].lam > 0.9, [(e.t_s, e.action, e.note) for e in run.events]


def test_the_field_day_scenario_exercises_every_trigger():
    """Our long scenario: a lost relay, a re-tasking, battery reliefs and spent batteries.

    Each is acted on (a re-plan, a repair or a relief), and everything adopted passes the
    verifier at the time it is adopted.
    """
    scenario = read_scenario(ROOT / "instances" / "scenarios" / "field-day.json")
    run = replay(scenario, "two-step")
    triggers = " ".join(e.trigger for e in run.events)
    for words in ("R2 lost", "APP2 re-tasked", "battery", "battery empty"):
        assert words in triggers, words
    assert sum(e.action == "relief" for e in run.events) == scenario.battery.spares
    for t, configuration in _adopted(run, scenario):
        report = verify(instance_at(scenario, t), configuration, target=0.0)
        assert report.feasible, (t, report.reasons)
