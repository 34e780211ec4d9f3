"""The independent safety checker, and thousands of real plans it must pass."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from skyhaul_opt.migration.plan import plan_migration
from skyhaul_opt.migration.safety import check_separation, positions_at

MIGRATIONS = 2000
CHUNKS = 8  # the migrations run in chunks, so that a failure names a reproducible seed
SEED = 7_2024


def traj(*rows):
    """A trajectory array from rows ``(t, x, y, z)``."""
    return np.array(rows, dtype=float)


@pytest.mark.parametrize("chunk", range(CHUNKS))
def test_random_migrations_are_planned_safe(chunk, wide_instance, random_migration):
    """2000 random migrations (<= 30 UAVs): every plan is safe by the checker, re-run on its legs.

    Old and new configurations are random (uniform and lattice positions, launches, returns,
    initial deployments, other depots); each plan's own safety report and a fresh
    check_separation of its legs' trajectories must show no pair below the safety distance.
    The chunk also checks that it exercised launches, returns, several layers and the ground.
    """
    safety = wide_instance.flight.safety_distance
    rng = np.random.default_rng([SEED, chunk])
    seen = {"launch": 0, "return": 0, "from ground": 0, "3+ layers": 0, "large": 0}
    for _ in range(MIGRATIONS // CHUNKS):
        old, new, depot = random_migration(rng)
        plan = plan_migration(wide_instance, old, new, depot=depot)
        assert len(plan.legs) <= 30
        assert plan.safety.safe and plan.safety.violations == []
        trajectories = {leg.move.vehicle: leg.trajectory for leg in plan.legs}
        assert len(trajectories) == len(plan.legs)  # vehicle ids are unique
        error = wide_instance.altitude.error
        report = check_separation(trajectories, safety, altitude_error=error)
        assert report.safe, (old, new, depot, report.violations[:3])
        assert report.min_separation >= safety - 1e-6
        assert report.min_separation == pytest.approx(plan.safety.min_separation)
        relays = plan.moves.relay_moves
        seen["launch"] += any(m.start_on_ground for m in relays) and old is not None
        seen["return"] += any(m.end_on_ground for m in relays)
        seen["from ground"] += old is None
        seen["3+ layers"] += plan.colouring.colours >= 3
        seen["large"] += len(plan.legs) >= 20
    assert all(seen.values()), seen


def test_a_planted_crossing_is_found_with_its_pair_time_and_distance():
    """Two vehicles crossing mid-segment at the same moment, 4 m apart vertically: one violation.

    A flies east along y = 0 at 60 m, B north along x = 0 at 64 m; both reach the origin at
    t = 7.5 s, between breakpoints. A third vehicle stays far away and is not reported.
    """
    a = traj((0, -75, 0, 60), (5, -25, 0, 60), (15, 75, 0, 60))
    b = traj((0, 0, -75, 64), (15, 0, 75, 64))
    c = traj((0, 500, 500, 60), (15, 500, 400, 60))
    report = check_separation({"B": b, "A": a, "C": c}, safety=10.0)
    assert not report.safe
    assert len(report.violations) == 1
    violation = report.violations[0]
    assert (violation.first, violation.second) == ("A", "B")
    assert violation.time == pytest.approx(7.5)
    assert violation.distance == pytest.approx(4.0)
    assert report.min_separation == pytest.approx(4.0)
    assert report.closest == ("A", "B") and report.time == pytest.approx(7.5)


def test_the_closest_approach_inside_a_segment_is_found_exactly():
    """A closest approach of sqrt(50) m at t = 4.5 s, strictly between breakpoints.

    A: x = -50 + 10 t, B: y = -40 + 10 t, both at 60 m, over 0..10 s. The squared distance
    (-50 + 10 t)^2 + (-40 + 10 t)^2 is least at t = 4.5 s: sqrt(50) = 7.07 m, below the 10 m
    safety distance, while at every breakpoint (t = 0, 10) they are more than 60 m apart.
    """
    a = traj((0, -50, 0, 60), (10, 50, 0, 60))
    b = traj((0, 0, -40, 60), (10, 0, 60, 60))
    report = check_separation({"A": a, "B": b}, safety=10.0)
    assert report.min_separation == pytest.approx(math.sqrt(50.0))
    assert report.time == pytest.approx(4.5)
    assert [(v.first, v.second) for v in report.violations] == [("A", "B")]
    breakpoints = np.unique(np.concatenate([a[:, 0], b[:, 0]]))
    at_breakpoints = np.linalg.norm(
        positions_at(a, breakpoints) - positions_at(b, breakpoints), axis=1
    )
    assert at_breakpoints.min() > 60.0  # breakpoint sampling alone would call this safe


def _random_trajectory(rng):
    count = int(rng.integers(1, 6))
    times = np.sort(rng.uniform(0.0, 20.0, count))
    times = times + np.arange(count) * 1e-3  # strictly increasing
    points = rng.uniform(-15.0, 15.0, (count, 3))
    return np.column_stack([times, points])


def _max_speed(trajectory):
    if len(trajectory) < 2:
        return 0.0
    steps = np.diff(trajectory, axis=0)
    return float(np.max(np.linalg.norm(steps[:, 1:], axis=1) / steps[:, 0]))


def _assert_exact_against_sampling(trajectories, report, distance):
    """Each reported pair's minimum is never beaten by dense sampling and within its error.

    ``distance(a, b)`` is the distance of positions ``a`` and ``b`` (rows) the checker means.
    Sampling covers 4001 instants with the holds before and after each span; it misses the
    exact minimum by at most the step times the two vehicles' top speeds. The reported
    instant must give the reported distance.
    """
    names = sorted(trajectories)
    assert len(report.violations) == len(names) * (len(names) - 1) // 2
    samples = np.linspace(-1.0, 21.0, 4001)
    step = samples[1] - samples[0]
    positions = {n: positions_at(t, samples) for n, t in trajectories.items()}
    for violation in report.violations:
        first, second = trajectories[violation.first], trajectories[violation.second]
        sampled = distance(positions[violation.first], positions[violation.second])
        slack = (_max_speed(first) + _max_speed(second)) * step / 2
        assert violation.distance <= sampled.min() + 1e-9
        assert sampled.min() <= violation.distance + slack + 1e-9
        at = np.array([violation.time])
        here = distance(positions_at(first, at), positions_at(second, at))
        assert here[0] == pytest.approx(violation.distance, abs=1e-9)
    assert report.min_separation == pytest.approx(min(v.distance for v in report.violations))


@pytest.mark.parametrize("seed", range(40))
def test_exact_minimum_agrees_with_dense_sampling(seed):
    """Random trajectories: each pair's exact minimum is <= the sampled one and within its error.

    With the safety distance set huge, every pair is reported with its closest approach, and
    dense sampling of the 3-D distance never beats it (:func:`_assert_exact_against_sampling`).
    """
    rng = np.random.default_rng(seed)
    trajectories = {f"V{k}": _random_trajectory(rng) for k in range(int(rng.integers(2, 6)))}
    report = check_separation(trajectories, safety=1e9)
    _assert_exact_against_sampling(trajectories, report, lambda a, b: np.linalg.norm(a - b, axis=1))


def test_a_vehicle_that_has_arrived_still_counts_while_it_holds():
    """A finishes at t = 10 s and holds; B passes 3 m from it at t = 20 s: a violation at 20 s."""
    a = traj((0, 0, 0, 60), (10, 0, 3, 60))
    b = traj((0, -100, 0, 60), (40, 100, 0, 60))
    report = check_separation({"A": a, "B": b}, safety=10.0)
    assert [(v.first, v.second) for v in report.violations] == [("A", "B")]
    assert report.violations[0].time == pytest.approx(20.0)
    assert report.violations[0].distance == pytest.approx(3.0)


def test_a_vehicle_holds_its_first_position_before_its_trajectory_starts():
    """C's trajectory starts at t = 30 s; B passes 2 m from C's first position at t = 20 s."""
    b = traj((0, -100, 0, 60), (40, 100, 0, 60))
    c = traj((30, 0, 2, 60), (40, 50, 50, 60))
    report = check_separation({"B": b, "C": c}, safety=10.0)
    assert report.violations[0].time == pytest.approx(20.0)
    assert report.violations[0].distance == pytest.approx(2.0)


def test_vehicles_standing_still_at_one_instant_are_compared():
    """Two single-row trajectories at the same instant, 3 m apart: a violation of 3 m."""
    report = check_separation({"A": traj((5, 0, 0, 60)), "B": traj((5, 3, 0, 60))}, 10.0)
    assert report.min_separation == pytest.approx(3.0)
    assert len(report.violations) == 1


def test_the_tolerance_only_forgives_rounding():
    """Pairs 1e-7 m inside the safety distance pass (tolerance 1e-6), 1e-5 m inside do not."""
    a = traj((0, 0, 0, 60), (10, 0, 0, 60))
    for gap, unsafe in ((10.0, False), (10.0 - 1e-7, False), (10.0 - 1e-5, True)):
        b = traj((0, gap, 0, 60), (10, gap, 0, 60))
        assert check_separation({"A": a, "B": b}, 10.0).safe is not unsafe


@pytest.mark.parametrize("trajectories", [{}, {"solo": traj((0, 0, 0, 0), (10, 5, 5, 60))}])
def test_fewer_than_two_vehicles_are_trivially_safe(trajectories):
    """No pair to check: safe, infinite separation, no closest pair or instant."""
    report = check_separation(trajectories, 10.0)
    assert report.safe and report.violations == []
    assert report.min_separation == math.inf
    assert report.closest is None and report.time is None


def test_involving_checks_only_the_pairs_of_one_vehicle():
    """``involving="C"``: A and B crossing is not reported, C meeting A is, with its distance."""
    trajectories = {
        "A": traj((0, 0, 0, 60), (10, 100, 0, 60)),
        "B": traj((0, 50, -100, 60), (10, 50, 100, 60)),  # crosses A at (50, 0) at t = 5
        "C": traj((0, 0, 8, 60)),  # 8 m from A's start
    }
    everything = check_separation(trajectories, 10.0)
    assert {(v.first, v.second) for v in everything.violations} == {("A", "B"), ("A", "C")}
    only_c = check_separation(trajectories, 10.0, involving="C")
    assert [(v.first, v.second) for v in only_c.violations] == [("A", "C")]
    assert only_c.min_separation == pytest.approx(8.0)


def test_layers_the_safety_distance_plus_twice_the_error_apart_pass_closer_ones_do_not():
    """Stacked hovering vehicles, 2 m altitude error: 14 m apart count 10 m (safe), 12 m fail.

    Without the error the same 12 m stack passes; the report records the error it assumed.
    """
    low = traj((0, 0, 0, 60), (10, 0, 0, 60))
    for gap, safe in ((14.0, True), (12.0, False)):
        high = traj((0, 0, 0, 60 + gap), (10, 0, 0, 60 + gap))
        report = check_separation({"A": low, "B": high}, 10.0, altitude_error=2.0)
        assert report.safe is safe and report.altitude_error == 2.0
        assert report.min_separation == pytest.approx(gap - 4.0)
    assert check_separation({"A": low, "B": high}, 10.0).safe


@settings(max_examples=200, deadline=None)
@given(
    horizontal=st.floats(0.0, 30.0),
    vertical=st.floats(-30.0, 30.0),
    error=st.floats(0.0, 5.0),
)
def test_a_hovering_pair_counts_its_vertical_distance_less_twice_the_error(
    horizontal, vertical, error
):
    """Any offset: distance = hypot(horizontal, max(|dz| - 2 e, 0)), never below horizontal."""
    a = traj((0, 0, 0, 60), (10, 0, 0, 60))
    b = traj((0, horizontal, 0, 60 + vertical), (10, horizontal, 0, 60 + vertical))
    report = check_separation({"A": a, "B": b}, 1e9, altitude_error=error)
    expected = math.hypot(horizontal, max(abs(vertical) - 2 * error, 0.0))
    assert report.min_separation == pytest.approx(expected, abs=1e-9)


def _worst_case_distance(first, second, error):
    """Least distance when each vehicle is anywhere up to ``error`` above or below its point."""
    relative = first - second
    vertical = np.maximum(np.abs(relative[:, 2]) - 2 * error, 0.0)
    return np.hypot(np.linalg.norm(relative[:, :2], axis=1), vertical)


@pytest.mark.parametrize("seed", range(40))
def test_the_altitude_margin_stays_exact_against_dense_sampling(seed):
    """Random climbing and descending trajectories with an error of 0.5-4 m: exact minimum.

    The shrunk vertical distance has kinks where the true one crosses +-2 e, inside intervals;
    the checker splits there. Dense sampling of the worst case (each vehicle moved 2 e towards
    the other, vertically) never beats the exact minimum and misses it by at most the sampling
    step times the top speeds.
    """
    rng = np.random.default_rng([seed, 15])
    error = float(rng.uniform(0.5, 4.0))
    trajectories = {f"V{k}": _random_trajectory(rng) for k in range(int(rng.integers(2, 6)))}
    report = check_separation(trajectories, safety=1e9, altitude_error=error)
    _assert_exact_against_sampling(
        trajectories, report, lambda a, b: _worst_case_distance(a, b, error)
    )


def test_a_negative_altitude_error_is_refused():
    """altitude_error < 0 is a programming error: ValueError naming it."""
    with pytest.raises(ValueError, match="altitude_error"):
        check_separation({"A": traj((0, 0, 0, 60))}, 10.0, altitude_error=-1.0)
