"""Bounded work: every method estimates its size before building and refuses what is too big.

Before :mod:`skyhaul_opt.workload`, an application 3e5 m away (or up to 1e308 m) made the
chain methods run for minutes or forever, a 1e-9 deg yaw step and a 1e-3 m MILP ring step died
of ``MemoryError`` after allocating gigabytes (a ring step below 0.1 m is now refused by its
range, and the finest grid the ranges allow by the grid estimate), and ``relays.max_fleet``
was only noticed by the verifier after the whole run. These tests run in-process; their time
bounds are generous (a refusal takes milliseconds), performance targets belong in the
benchmarks.
"""

from __future__ import annotations

import dataclasses
import re
import time
import warnings

import numpy as np
import pytest

from skyhaul_opt import MilpParams, MilpSteinerParams, Status, solve
from skyhaul_opt.errors import InfeasibleInstanceError, InputError
from skyhaul_opt.formulations.grid import GridParameters
from skyhaul_opt.heuristics import clock as clock_module
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.instance.model import Application
from skyhaul_opt.instance.random_instances import random_document
from skyhaul_opt.verifier import verify
from skyhaul_opt.workload import WorkLimitError, WorkLimits, chain_relays_estimate

RELAY_METHODS = ("two-step", "air-part", "maxcap", "steiner-mst", "milp", "milp-steiner")
GENEROUS_S = 20.0


def _unseeded(method: str) -> dict:
    """The milp's keywords without its automatic seeds (the heuristic runs before the MILP)."""
    return {"auto_seed": False} if method == "milp" else {}


def _far(paper_instances, distance: float):
    """exp1-far with APP1 moved ``distance`` m north (built past the reader's range check)."""
    base = paper_instances["exp1-far"]
    apps = (Application("APP1", 0.0, distance, 450.0), base.applications[1])
    return dataclasses.replace(base, applications=apps)


def _one_line(message: str) -> None:
    assert "\n" not in message
    assert not re.search(r"\d{12,}", message), message  # no 309-digit distances


@pytest.mark.parametrize("distance", [3e5, 1e308])
@pytest.mark.parametrize("method", RELAY_METHODS)
def test_a_far_application_is_refused_at_once_with_one_line(paper_instances, method, distance):
    """3e5 m and 1e308 m: one line naming the estimate and the option, no RuntimeWarning."""
    instance = _far(paper_instances, distance)
    begin = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(WorkLimitError) as caught:
            solve(instance, method, **_unseeded(method))
    assert time.perf_counter() - begin < GENEROUS_S
    message = str(caught.value)
    _one_line(message)
    assert message.startswith(f"exp1-far.json: {method}: ")
    assert "more than the limit" in message and "raise it with max_" in message
    assert caught.value.exit_code == 2


def test_the_limit_is_an_option_and_its_estimate_is_the_chain_bound(paper_instances):
    """The relay estimate of 1e5 m is a few hundred; a lower max_estimated_relays refuses it."""
    instance = _far(paper_instances, 1e5)
    estimate = chain_relays_estimate(instance, 1.0)
    assert 300 < estimate < WorkLimits().max_estimated_relays
    with pytest.raises(WorkLimitError, match=r"is \d+, more than the limit of 100;"):
        solve(instance, "air-part", max_estimated_relays=100)


def test_an_application_1e5_m_away_is_solved_within_the_default_limits(paper_instances):
    """1e5 m (the reader's largest distance) stays within the limits and is solved."""
    instance = _far(paper_instances, 1e5)
    begin = time.perf_counter()
    result = solve(instance, "maxcap")
    assert time.perf_counter() - begin < 60.0
    assert result.feasible, result.message
    solution, report = result.solution, result.report
    assert report.feasible and solution.configuration.relay_count > 300


@pytest.mark.parametrize("method", ["two-step", "air-part", "maxcap"])
def test_a_tiny_yaw_step_is_refused_before_any_work(paper_instances, method):
    """yaw_step_deg 1e-9 would mean 3.6e11 GS yaws: refused, naming max_yaw_candidates."""
    begin = time.perf_counter()
    with pytest.raises(WorkLimitError, match=r"GS yaw candidates.*max_yaw_candidates") as caught:
        solve(paper_instances["exp1-far"], method, yaw_step_deg=1e-9)
    assert time.perf_counter() - begin < GENEROUS_S
    _one_line(str(caught.value))


@pytest.mark.parametrize("method", ["milp", "milp-steiner"])
def test_a_tiny_ring_step_is_refused_before_any_allocation(paper_instances, method):
    """The finest grid the ranges allow is refused by the grid estimate, not by a MemoryError.

    A 1e-3 m ring step is now out of range; 0.1 m rings with a point every 0.01 deg (1.3e8
    points on exp1-far) are what the grid-points limit refuses before anything is allocated.
    """
    with pytest.raises(InputError, match=r"ring_step_m: must be >= 0\.1, got 0\.001"):
        GridParameters(ring_step_m=1e-3)
    grid = GridParameters(ring_step_m=0.1, angle_step_deg=0.01)
    params = (MilpParams if method == "milp" else MilpSteinerParams)(grid=grid)
    begin = time.perf_counter()
    with pytest.raises(WorkLimitError, match=r"grid points.*max_grid_points") as caught:
        solve(paper_instances["exp1-far"], method, params=params, **_unseeded(method))
    assert time.perf_counter() - begin < GENEROUS_S
    _one_line(str(caught.value))


def test_tables_too_large_for_the_memory_limit_are_refused_before_they_are_built(
    paper_instances,
):
    """The table estimate (node pairs, yaw combinations) is checked after the grid."""
    with pytest.raises(WorkLimitError, match=r"MILP tables' memory.*max_table_mib"):
        solve(paper_instances["exp1-far"], "milp", max_table_mib=0.1, auto_seed=False)


def test_a_time_limit_returns_a_verified_configuration_on_40_applications():
    """two-step with time_limit 0.5 s on 40 random applications: verified, marked stopped."""
    rng = np.random.default_rng(7)
    instance = instance_from_document(random_document(rng, "r40", 40, 2500.0))
    begin = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        result = solve(instance, "two-step", time_limit=0.5)
    assert time.perf_counter() - begin < 30.0
    assert result.feasible, result.message
    solution, report = result.solution, result.report
    assert report.feasible
    assert verify(instance, solution.configuration, target=1.0).feasible
    assert solution.statistics["stopped"] == "time limit"


def test_progress_lines_reach_the_callable(paper_instances, monkeypatch):
    """With progress lines due at every step, the radial search reports its yaws."""
    monkeypatch.setattr(clock_module, "PROGRESS_EVERY_S", 0.0)
    lines: list[str] = []
    solve(paper_instances["exp1-far"], "air-part", progress=lines.append)
    assert any(line.startswith("radial: GS yaw") for line in lines)
    assert all("\n" not in line for line in lines)


def _fleet_instance(fleet: int):
    return instance_from_document(
        {
            "name": "fleet",
            "radio_profile": "wap60g-paper",
            "ground_station": {"radios": "unlimited"},
            "relays": {"radios": 2, "offsets_deg": [0, 180], "max_fleet": fleet},
            "applications": [{"id": "A", "x": 1500.0, "y": 0.0, "demand_mbps": 300}],
        }
    )


@pytest.mark.parametrize("method", [*RELAY_METHODS, "min-drone"])
def test_a_fleet_smaller_than_the_chain_bound_is_refused_before_any_work(method):
    """1500 m needs at least 4 relays at any yaw: a fleet of 2 is 'no configuration' (exit 3).

    The run returns status INFEASIBLE; ``raise_for_status`` raises the InfeasibleInstanceError.
    """
    result = solve(_fleet_instance(2), method, **_unseeded(method))
    assert result.status is Status.INFEASIBLE and result.solution is None
    with pytest.raises(InfeasibleInstanceError, match=r"relays\.max_fleet: no configuration") as e:
        result.raise_for_status()
    assert e.value.exit_code == 3
    _one_line(str(e.value))
    assert result.message == str(e.value)


def test_zero_max_hop_and_negative_relay_limit_are_input_errors(paper_instances):
    """max_hop_m 0 (steiner-mst) and relay_limit -1 (milp) exit 2 at the solver boundary."""
    with pytest.raises(InputError, match="max_hop_m: must be > 0, got 0") as e:
        solve(paper_instances["exp1-far"], "steiner-mst", max_hop_m=0.0)
    assert e.value.exit_code == 2
    with pytest.raises(InputError, match="relay_limit: must be >= 0, got -1") as e:
        solve(paper_instances["exp1-far"], "milp", relay_limit=-1, auto_seed=False)
    assert e.value.exit_code == 2


def test_work_limits_must_be_positive():
    """A zero or negative limit is an argument error naming the option."""
    with pytest.raises(InputError, match="<argument>: max_grid_points: must be > 0"):
        WorkLimits(max_grid_points=0)
