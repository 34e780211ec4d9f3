"""The MILP window move: never a worse incumbent, and real improvements where there is room.

It proves that the restricted MILP returns either nothing or a verifier-feasible
configuration with fewer relays (on every window of the move and on random windows,
hypothesis), that it finds the MILP's count on exp1-far from two-step's six relays, that a
window where HiGHS misreports its objective no longer fails, and that ``lns`` through the
registry is never worse than without the move.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from skyhaul_opt import solve
from skyhaul_opt.formulations.milp_window import (
    WindowSettings,
    milp_window_move,
    relay_windows,
    solve_window,
)
from skyhaul_opt.formulations.window_grid import Window
from skyhaul_opt.heuristics.clock import RunClock
from skyhaul_opt.heuristics.lns.search import solve_lns
from skyhaul_opt.heuristics.two_step import solve_two_step
from skyhaul_opt.instance import read_instance
from skyhaul_opt.verifier import verify

ROOT = Path(__file__).resolve().parents[2]
SEEDS = {}


def _seed(name: str):
    """An instance and two-step's configuration on it (computed once)."""
    if name not in SEEDS:
        folder = "paper" if name.startswith("exp") else "small"
        instance = read_instance(ROOT / "instances" / folder / f"{name}.json")
        SEEDS[name] = (instance, solve_two_step(instance, 1.0).configuration)
    return SEEDS[name]


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.sampled_from(["exp1-far", "small-a3-r2-02", "small-a4-r3-01", "small-a4-r2-03"]),
    st.floats(-1.0, 1.0),
    st.floats(-1.0, 1.0),
    st.floats(30.0, 150.0),
)
def test_a_window_never_returns_a_worse_incumbent(name, u, v, radius):
    """Any window: nothing, or a verifier-feasible configuration with fewer relays."""
    instance, incumbent = _seed(name)
    reach = float(np.max(np.hypot(*instance.app_positions.T)))
    window = Window((u * reach, v * reach), radius)
    found = solve_window(instance, incumbent, window, 1.0, WindowSettings(), seconds=1.0)
    if found is not None:
        assert found.relay_count < incumbent.relay_count
        report = verify(instance, found, target=1.0)
        assert report.feasible, report.reasons


@pytest.mark.parametrize("name", ["exp1-far", "small-a3-r2-02", "small-a4-r3-01"])
def test_every_relay_window_is_no_worse_and_some_improve(name):
    """Each window of the move: nothing, or verified with fewer relays; exp1-far improves."""
    instance, incumbent = _seed(name)
    improved = 0
    for window in relay_windows(incumbent, WindowSettings()):
        found = solve_window(instance, incumbent, window, 1.0, WindowSettings(), seconds=2.0)
        if found is not None:
            improved += 1
            assert found.relay_count < incumbent.relay_count
            assert verify(instance, found, target=1.0).feasible
    if name == "exp1-far":
        assert improved >= 1


def test_a_window_where_highs_misreports_its_objective_still_solves():
    """small-a1-r3-04, lns's one relay: HiGHS said objective 0 for the warm start of cost 1.

    The run used to fail with FormulationError ("1 relays decoded, the model has 0"); with the
    objective taken from the solution it returns nothing better, and no error.
    """
    instance = read_instance(ROOT / "instances" / "small" / "small-a1-r3-04.json")
    incumbent = solve_lns(instance, 1.0).configuration
    assert incumbent.relay_count == 1
    (window, *_) = relay_windows(incumbent, WindowSettings())
    assert solve_window(instance, incumbent, window, 1.0, WindowSettings(), seconds=5.0) is None


def test_the_window_by_the_gs_finds_the_milps_count_on_exp1_far():
    """From two-step's 6 relays on exp1-far, the move reaches 2 (the full MILP's count).

    Each window gets 30 s instead of the default 4 s: the claim is what the move finds, and a
    slow machine once stopped a window at 4 s with 3 relays.
    """
    instance, incumbent = _seed("exp1-far")
    assert incumbent.relay_count == 6
    current, steps = incumbent, 0
    patient = WindowSettings(seconds=30.0)
    while (found := milp_window_move(instance, current, 1.0, RunClock(300.0), patient)) is not None:
        assert found.relay_count < current.relay_count
        current, steps = found, steps + 1
    assert steps >= 1 and current.relay_count == 2
    assert verify(instance, current, target=1.0).feasible


def test_windows_start_by_the_gs_and_never_repeat_a_relay_set():
    """One window per distinct set of k nearest relays; the first holds the GS's nearest."""
    _, incumbent = _seed("small-a4-r3-01")
    windows = relay_windows(incumbent, WindowSettings(relays=2))
    nearest = min(incumbent.relays, key=lambda r: np.hypot(r.x, r.y))
    assert 1 <= len(windows) <= incumbent.relay_count
    assert windows[0].contains(np.array([[nearest.x, nearest.y]]))[0]
    assert len({w.centre for w in windows}) == len(windows)


def test_an_expired_clock_tries_no_window():
    """At the time limit the move returns at once without solving."""
    instance, incumbent = _seed("exp1-far")
    assert milp_window_move(instance, incumbent, 1.0, RunClock(0.0)) is None


def test_bad_settings_are_refused():
    """Window settings out of range raise ValueError naming the field."""
    with pytest.raises(ValueError, match="relays"):
        WindowSettings(relays=0)
    with pytest.raises(ValueError, match="seconds"):
        WindowSettings(seconds=0.0)


def test_lns_with_the_move_is_never_worse_than_without():
    """The registered lns (with the MILP window) never has more relays than the bare search."""
    instance = read_instance(ROOT / "instances" / "small" / "small-a4-r3-01.json")
    bare = solve_lns(instance, 1.0).configuration.relay_count
    result = solve(instance, "lns")
    assert result.feasible, result.message
    solution, report = result.solution, result.report
    assert report.feasible
    assert solution.configuration.relay_count <= bare
    assert "large_moves" in solution.statistics
