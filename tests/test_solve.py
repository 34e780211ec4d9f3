"""The solve pipeline: pre-check, verification of every solver output, method defaults."""

from __future__ import annotations

import pytest

from skyhaul_opt import methods
from skyhaul_opt.configuration import Configuration, NodePose, SolverOutput
from skyhaul_opt.errors import InfeasibleInstanceError, InputError, NoSolutionError
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.solve import solve


def test_min_drone_solution_records_method_target_metrics_and_time(paper_instances):
    """The solution carries the verifier's metrics and the solver's statistics."""
    solution, report = solve(paper_instances["exp1-far"], "min-drone")
    assert solution.method == "min-drone" and solution.target_lambda == 0.0
    assert solution.metrics["lambda"] == pytest.approx(report.lam)
    assert solution.metrics["relays"] == 0
    assert set(solution.metrics["throughput_mbps"]) == {"APP1", "APP2"}
    assert solution.statistics["solve_seconds"] >= 0


def test_a_solver_output_the_verifier_rejects_is_never_returned(paper_instances, monkeypatch):
    """A broken configuration from a solver raises NoSolutionError with the reasons."""

    def broken(instance, target_lambda):
        apps = [NodePose(a.id, a.x, a.y, 0.0) for a in instance.applications]
        config = Configuration.with_paths(
            NodePose("GS", 0, 0, 0), [], apps, {"APP1": ["APP1", "R9", "GS"], "APP2": ["APP2"]}
        )
        return SolverOutput(config)

    fake = methods.Method("broken", "test", broken, measures_lambda=True)
    monkeypatch.setitem(methods.METHODS, "broken", fake)
    with pytest.raises(NoSolutionError, match="R9, which is not deployed"):
        solve(paper_instances["exp1-near"], "broken")


def test_a_target_above_what_min_drone_reaches_is_refused(paper_instances):
    """With --target-lambda 1 MinDrone's exp1-far configuration is rejected."""
    with pytest.raises(NoSolutionError, match="below the target 1"):
        solve(paper_instances["exp1-far"], "min-drone", target_lambda=1.0)


def test_infeasible_sessions_stop_before_the_solver(base_document, monkeypatch):
    """The pre-check names the session; the solver is never called."""
    base_document["applications"][0]["demand_mbps"] = 1500
    instance = instance_from_document(base_document)
    monkeypatch.setitem(
        methods.METHODS,
        "min-drone",
        methods.Method(
            "min-drone", "x", lambda i, t: pytest.fail("solver ran"), measures_lambda=True
        ),
    )
    with pytest.raises(InfeasibleInstanceError, match="session APP1"):
        solve(instance, "min-drone")


def test_unknown_method_and_bad_target_are_input_errors(paper_instances):
    """Bad arguments are InputErrors naming the option."""
    with pytest.raises(InputError, match="--method"):
        solve(paper_instances["exp1-near"], "nope")
    with pytest.raises(InputError, match="--target-lambda"):
        solve(paper_instances["exp1-near"], "min-drone", target_lambda=-0.1)
