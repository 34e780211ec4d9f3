"""The lns method: verified at every accepted move, never worse than its seeds.

It also reaches the MILP's counts on the paper's experiments and the small suite's optima.
"""

from __future__ import annotations

import csv
import dataclasses
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from skyhaul_opt import solve
from skyhaul_opt.errors import NoSolutionError, TargetNotMetError
from skyhaul_opt.heuristics.lns.search import improve, solve_lns
from skyhaul_opt.heuristics.two_step import solve_two_step
from skyhaul_opt.instance import instance_from_document, read_instance
from skyhaul_opt.verifier import verify

ROOT = Path(__file__).resolve().parents[3]
PAPER = ROOT / "instances" / "paper"


def test_exp1_far_needs_the_milps_two_relays():
    """exp1-far at lambda 1: two relays near the GS, one long hop each (two-step: 6)."""
    result = solve(read_instance(PAPER / "exp1-far.json"), "lns", 1.0)
    assert result.feasible, result.message
    solution, report = result.solution, result.report
    assert report.feasible and report.lam >= 1 - 1e-6
    assert solution.configuration.relay_count == 2
    assert solution.statistics["two_step_relays"] == 6


@pytest.mark.parametrize("name", ["exp1-near", "exp2", "exp3-before", "exp3-after"])
def test_paper_experiments_at_the_milps_committed_count(name):
    """The MILP's committed results (README): one relay on each of these at lambda 1."""
    result = solve(read_instance(PAPER / f"{name}.json"), "lns", 1.0)
    assert result.feasible, result.message
    solution, report = result.solution, result.report
    assert report.feasible
    assert solution.configuration.relay_count <= 1


def _proven_optima() -> dict[str, int]:
    rows = csv.DictReader((ROOT / "benchmarks" / "results" / "small" / "gap.csv").open())
    return {
        r["instance"]: int(r["milp_relays"])
        for r in rows
        if r["method"] == "two-step" and r["milp_status"] == "optimal"
    }


def test_optimal_wherever_the_milp_proved_optimality_on_small():
    """Every small instance with a proven MILP optimum (committed gap.csv): lns reaches it."""
    optima = _proven_optima()
    assert len(optima) >= 40
    for name, relays in sorted(optima.items()):
        instance = read_instance(ROOT / "instances" / "small" / f"{name}.json")
        result = solve(instance, "lns")
        assert result.feasible, (name, result.message)
        solution, report = result.solution, result.report
        assert report.feasible, name
        assert solution.configuration.relay_count == relays, name


@st.composite
def _instances(draw):
    """2-4 applications within 40 deg (8 deg apart or more), sharing one or two GS radios."""
    count = draw(st.integers(2, 4))
    apps = [
        {
            "id": f"A{k}",
            "r": draw(st.floats(250.0, 600.0)),
            "theta_deg": 12.0 * k + draw(st.floats(0.0, 4.0)),
            "demand_mbps": draw(st.floats(150.0, 450.0)),
        }
        for k in range(count)
    ]
    document = {
        "name": "h",
        "radio_profile": "wap60g-paper",
        "ground_station": {"radios": draw(st.integers(1, 2))},
        "relays": {"radios": draw(st.integers(2, 3))},
        "applications": apps,
    }
    return instance_from_document(document)


@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_instances())
def test_every_accepted_move_is_verified_and_never_adds_relays(instance):
    """Each accepted configuration passes the verifier at the target and drops relays.

    The verifier runs independently on every configuration the search accepts, each has
    fewer relays than the one before, and the result is never worse than the seed.
    """
    try:
        seed = solve_two_step(instance, 1.0).configuration
    except (TargetNotMetError, NoSolutionError):
        return  # no seed at the target: nothing to improve
    counts = [seed.relay_count]

    def check(move, configuration):
        report = verify(instance, configuration, target=1.0)
        assert report.feasible, (move, report.reasons)
        assert configuration.relay_count < counts[-1], move
        counts.append(configuration.relay_count)

    best, _ = improve(instance, seed, 1.0, on_accept=check)
    assert verify(instance, best, target=1.0).feasible
    assert best.relay_count == counts[-1] <= seed.relay_count


def test_target_not_met_improves_the_best_configuration_below_it():
    """A GS radio too small for the demands: the error carries a verified, no larger config.

    lns raises TargetNotMetError with a configuration verified at the level two-step reached,
    with at most two-step's relays.
    """
    document = {
        "name": "tight",
        "radio_profile": "wap60g-paper",
        "ground_station": {"radios": 1},
        "relays": {"radios": 2},
        "applications": [
            {"id": "A", "r": 400, "theta_deg": 0, "demand_mbps": 800},
            {"id": "B", "r": 420, "theta_deg": 20, "demand_mbps": 800},
        ],
    }
    instance = instance_from_document(document)
    with pytest.raises(TargetNotMetError) as seeded:
        solve_two_step(instance, 1.0)
    with pytest.raises(TargetNotMetError) as caught:
        solve_lns(instance, 1.0)
    output = caught.value.output
    level = output.statistics["reached_target"]
    assert level == seeded.value.output.statistics["reached_target"]
    assert verify(instance, output.configuration, target=level).feasible
    assert output.configuration.relay_count <= seeded.value.output.configuration.relay_count


def test_time_limit_bounds_the_run_and_says_so():
    """With a tiny time limit the run stops with a verified configuration and says so."""
    instance = read_instance(PAPER / "exp1-far.json")
    output = solve_lns(instance, 1.0, time_limit=0.0)
    assert output.statistics["stopped"] == "time limit"
    assert verify(instance, output.configuration, target=1.0).feasible


def test_command_line_solves_and_refuses_foreign_options(skyhaul, tmp_path):
    """skyhaul solve --method lns writes a verified solution; --budget is refused in one line."""
    out = tmp_path / "s.json"
    result = skyhaul("solve", PAPER / "exp1-far.json", "--method", "lns", "-o", out)
    assert result.returncode == 0, result.stderr
    assert "relays    2" in result.stdout
    assert skyhaul("verify", PAPER / "exp1-far.json", out, "--target-lambda", "1").returncode == 0
    refused = skyhaul("solve", PAPER / "exp1-far.json", "--method", "lns", "--budget", "1")
    assert refused.returncode == 2
    assert "--budget" in refused.stderr and len(refused.stderr.strip().splitlines()) == 1


def test_a_large_move_is_kept_only_when_the_verifier_accepts_it():
    """A large move's configuration with fewer relays but broken routes is refused.

    The search verifies what a large move returns (it never trusts the move) and stops when
    the move's offer is refused.
    """
    instance = read_instance(PAPER / "exp1-far.json")
    seed = solve_two_step(instance, 1.0).configuration
    calls = []

    def broken(instance_, incumbent, target, clock):
        calls.append(incumbent.relay_count)
        if len(calls) > 1:
            return None
        # one relay fewer, but every route still names it: the verifier must refuse this
        return dataclasses.replace(incumbent, relays=incumbent.relays[1:])

    best, stats = improve(instance, seed, 1.0, large_moves=(broken,))
    assert stats.large == 0 and len(calls) == 1
    assert verify(instance, best, target=1.0).feasible
