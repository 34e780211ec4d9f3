"""The solve pipeline: pre-check, verification of every solver output, method defaults."""

from __future__ import annotations

import re
import time

import pytest

from skyhaul_opt import MinDroneParams, Status, methods, solve
from skyhaul_opt.configuration import Configuration, NodePose, SolverOutput
from skyhaul_opt.errors import InfeasibleInstanceError, InputError, NoSolutionError
from skyhaul_opt.instance import instance_from_document


def test_min_drone_solution_records_method_target_metrics_and_time(paper_instances):
    """The solution carries the verifier's metrics and the solver's statistics."""
    begin = time.perf_counter()
    result = solve(paper_instances["exp1-far"], "min-drone")
    wall = time.perf_counter() - begin
    assert result.status is Status.FEASIBLE and result.feasible and result.message == ""
    solution, report = result.solution, result.report
    assert solution.method == "min-drone" and solution.target_lambda == 0.0
    assert solution.metrics["lambda"] == pytest.approx(report.lam)
    assert solution.metrics["relays"] == 0
    assert set(solution.metrics["throughput_mbps"]) == {"APP1", "APP2"}
    assert solution.statistics["solve_seconds"] <= wall  # seconds (not ms), part of the call
    assert result.to_solution() is solution
    result.raise_for_status()  # met the target: nothing to raise


def test_a_solver_output_the_verifier_rejects_is_never_returned(paper_instances, monkeypatch):
    """A broken configuration from a solver: status NO_SOLUTION, the reasons in the message.

    No configuration comes along, and ``raise_for_status`` raises the NoSolutionError.
    """

    def broken(instance, target_lambda, params, limits, hooks):
        apps = [NodePose(a.id, a.x, a.y, 0.0) for a in instance.applications]
        config = Configuration.with_paths(
            NodePose("GS", 0, 0, 0), [], apps, {"APP1": ["APP1", "R9", "GS"], "APP2": ["APP2"]}
        )
        return SolverOutput(config)

    fake = methods.Method("broken", "test", broken, MinDroneParams, measures_lambda=True)
    monkeypatch.setitem(methods.METHODS, "broken", fake)
    result = solve(paper_instances["exp1-near"], "broken")
    assert result.status is Status.NO_SOLUTION and not result.feasible
    assert result.solution is None and result.configuration is None and result.report is None
    assert re.search("R9, which is not deployed", result.message)
    with pytest.raises(NoSolutionError, match="R9, which is not deployed"):
        result.raise_for_status()
    with pytest.raises(NoSolutionError, match="R9, which is not deployed"):
        result.to_solution()


def test_a_target_above_what_min_drone_reaches_is_refused(paper_instances):
    """With target_lambda 1 MinDrone's exp1-far configuration is rejected: NO_SOLUTION."""
    result = solve(paper_instances["exp1-far"], "min-drone", target_lambda=1.0)
    assert result.status is Status.NO_SOLUTION and result.solution is None
    assert result.target_lambda == 1.0
    with pytest.raises(NoSolutionError, match="below the target 1"):
        result.raise_for_status()


def test_infeasible_sessions_stop_before_the_solver(base_document, monkeypatch):
    """The pre-check names the session (status INFEASIBLE); the solver is never called."""
    base_document["applications"][0]["demand_mbps"] = 1500
    instance = instance_from_document(base_document)
    monkeypatch.setitem(
        methods.METHODS,
        "min-drone",
        methods.Method(
            "min-drone",
            "x",
            lambda *arguments: pytest.fail("solver ran"),
            MinDroneParams,
            measures_lambda=True,
        ),
    )
    result = solve(instance, "min-drone")
    assert result.status is Status.INFEASIBLE and result.solution is None
    assert re.search("session APP1", result.message)
    with pytest.raises(InfeasibleInstanceError, match="session APP1"):
        result.raise_for_status()


def test_unknown_method_and_bad_target_are_input_errors(paper_instances):
    """Bad arguments are raised as InputErrors naming the parameter."""
    with pytest.raises(InputError, match=r"<argument>: method: unknown method \"nope\""):
        solve(paper_instances["exp1-near"], "nope")
    with pytest.raises(InputError, match="target_lambda: must lie in"):
        solve(paper_instances["exp1-near"], "min-drone", target_lambda=-0.1)


def test_an_unknown_or_foreign_parameter_is_an_input_error(paper_instances):
    """A keyword that is no parameter of the method names it and lists the accepted ones."""
    with pytest.raises(InputError, match=r"bogus: is not a parameter of TwoStepParams \(accepted"):
        solve(paper_instances["exp1-near"], "two-step", bogus=1)
    with pytest.raises(InputError, match="time_limit: is not a parameter of MinDroneParams"):
        solve(paper_instances["exp1-near"], "min-drone", time_limit=1.0)
