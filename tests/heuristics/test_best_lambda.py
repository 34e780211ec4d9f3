"""The highest reachable lambda (bisection) and the best configuration below the target."""

from __future__ import annotations

from pathlib import Path

import pytest

from skyhaul_opt import Status, solve
from skyhaul_opt.bounds import gs_capacity_bound
from skyhaul_opt.errors import TargetNotMetError
from skyhaul_opt.heuristics.best_lambda import LAMBDA_TOLERANCE, highest_reachable
from skyhaul_opt.heuristics.clock import RunClock
from skyhaul_opt.instance import instance_from_document, read_instance
from skyhaul_opt.verifier import verify

ROOT = Path(__file__).resolve().parents[2]
# two-step and air-part reach lambda ~0.81 only (~3 s and ~2 s); its GS capacity bound is 1.013
UNREACHABLE = ROOT / "instances" / "paradise-enough" / "paradise-enough-z02-t08-a05.json"


def _threshold(t: float, calls: list[float]):
    """A monotone method: something (the level itself) is found exactly at levels <= t."""

    def found_at(level: float):
        calls.append(level)
        return ("config", level) if level <= t else None

    return found_at


@pytest.mark.parametrize("t", [0.9, 0.637, 0.5, 0.3333, 0.05, 0.0101, 0.999])
def test_bisection_ends_within_tolerance_below_the_threshold(t):
    """The level returned is one that succeeded, at most t, and within the tolerance of t."""
    calls: list[float] = []
    found = highest_reachable(_threshold(t, calls), 1.0, RunClock())
    assert found is not None
    level, what = found
    assert what == ("config", level) and level in calls
    assert level <= t
    assert t - level <= LAMBDA_TOLERANCE
    assert len(calls) <= 8  # log2(1 / 0.02) bisections, and the floor at most


def test_bisection_below_a_lower_high():
    """``high`` (e.g. the GS capacity bound) caps the search: no level at or above it."""
    calls: list[float] = []
    level, _ = highest_reachable(_threshold(1.0, calls), 0.42, RunClock())
    assert max(calls) < 0.42 and 0.42 - level <= LAMBDA_TOLERANCE


def test_nothing_found_at_any_level_gives_none():
    """A method that never finds anything: None, after a handful of levels down to the floor."""
    calls: list[float] = []

    def never(level: float):
        calls.append(level)
        return None

    assert highest_reachable(never, 1.0, RunClock()) is None
    assert min(calls) <= LAMBDA_TOLERANCE / 2 and len(calls) <= 8


def test_a_threshold_below_the_floor_gives_none():
    """Below the floor (half the tolerance) nothing is found: None, never a level above t."""
    assert highest_reachable(_threshold(0.005, []), 1.0, RunClock()) is None


def test_the_bisection_stops_at_the_clocks_limit_once_something_is_found():
    """With the limit already passed, the first level that succeeds is returned.

    The limit is soft while nothing is found (0.5 fails, the search goes on to 0.25); once a
    level succeeds the clock stops the bisection there, far from the threshold.
    """
    calls: list[float] = []
    clock = RunClock(time_limit=0.0)
    level, _ = highest_reachable(_threshold(0.3, calls), 1.0, clock)
    assert calls == [0.5, 0.25] and level == 0.25
    assert clock.stopped
    # without a limit the same method ends within the tolerance of 0.3
    level, _ = highest_reachable(_threshold(0.3, []), 1.0, RunClock())
    assert 0.3 - LAMBDA_TOLERANCE <= level <= 0.3


def test_the_clock_reports_progress_lines():
    """A progress callable with no interval gets one line per bisection step, with the bracket."""
    lines: list[str] = []
    highest_reachable(_threshold(0.6, []), 1.0, RunClock(progress=lines.append, every=0.0))
    assert lines and lines[0] == "highest lambda in [0.000, 1.000]"


@pytest.fixture(scope="module")
def two_step_best():
    instance = read_instance(UNREACHABLE)
    return instance, solve(instance, "two-step", 1.0)


def test_two_step_returns_its_verified_best_below_an_unreachable_target(two_step_best):
    """two-step cannot reach lambda 1 here: status TARGET_NOT_MET with its verified best.

    The solution is feasible at its own lambda, which is below 1, at most the GS capacity
    bound, and at least the level the bisection found; the message names that lambda, the
    relay count and the bound, and says the target is not proven unreachable (bound > 1).
    ``raise_for_status`` raises that message as a TargetNotMetError carrying the same best.
    """
    instance, result = two_step_best
    assert result.status is Status.TARGET_NOT_MET and not result.feasible
    report, solution = result.report, result.solution
    assert report is not None and solution is not None and report.feasible
    assert verify(instance, solution.configuration, target=report.lam).feasible
    bound = gs_capacity_bound(instance)
    assert 0.0 < report.lam < 1.0 and report.lam <= bound.lam
    statistics = solution.statistics
    assert statistics["target_met"] is False
    assert report.lam >= statistics["reached_target"] - 1e-6
    assert statistics["gs_capacity_bound"] == pytest.approx(bound.lam)
    assert solution.method == "two-step"
    assert solution.target_lambda == statistics["reached_target"]
    assert statistics["requested_target_lambda"] == 1.0
    assert solution.configuration.relay_count == report.relay_count
    assert result.relays == report.relay_count and result.lam == report.lam
    message = result.message
    assert f"best verified: lambda {report.lam:.4f} with {report.relay_count} relays" in message
    assert bound.describe() in message and "not proven unreachable" in message
    assert "\n" not in message
    with pytest.raises(TargetNotMetError) as caught:
        result.raise_for_status()
    assert str(caught.value) == message
    assert caught.value.solution is solution and caught.value.report is report


def test_a_target_above_the_gs_capacity_bound_is_proven_unreachable():
    """One GS radio for 1200 Mbps: lambda <= 1000 / 1200, and the message says it is proven.

    The best configuration lies below the bound and within the bisection's tolerance of it
    (here within twice its tolerance: two sessions 20 deg apart share the radio well).
    """
    document = {
        "name": "one-gs-radio-overloaded",
        "radio_profile": "wap60g-paper",
        "ground_station": {"radios": 1},
        "relays": {"radios": 3},
        "applications": [
            {"id": "A1", "r": 100.0, "theta_deg": 0.0, "demand_mbps": 600.0},
            {"id": "A2", "r": 120.0, "theta_deg": 20.0, "demand_mbps": 600.0},
        ],
    }
    instance = instance_from_document(document)
    bound = gs_capacity_bound(instance)
    assert bound.lam == pytest.approx(1000.0 / 1200.0) and bound.proves_unreachable(1.0)
    result = solve(instance, "two-step", 1.0)
    assert result.status is Status.TARGET_NOT_MET
    assert result.report.feasible
    assert bound.lam - 2 * LAMBDA_TOLERANCE <= result.report.lam <= bound.lam
    message = result.message
    assert message.endswith(f"{bound.describe()}: proven unreachable")
    assert "not proven" not in message
