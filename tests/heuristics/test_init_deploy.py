"""Init_Deploy: the fast multiplier search solves the same convex program as cvxpy + Clarabel.

Both are a user's choice (``init_deploy`` of the radial methods); these tests prove that they
agree, with and without the planner's capacity margin, and that the choice reaches the planner.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

from skyhaul_opt import solve
from skyhaul_opt.cli import main
from skyhaul_opt.errors import InputError
from skyhaul_opt.formulations.init_deploy_cvx import relax_cvx
from skyhaul_opt.heuristics.init_deploy import (
    FirstHops,
    current_relaxation,
    relax,
    relaxation_solver,
    relaxed_hops,
)
from skyhaul_opt.margins import CAPACITY_MARGIN_MBPS


def random_sector(rng, profile):
    """1-7 sessions at 200-900 m, 80-400 Mbps, first hops -40..40 deg off boresight."""
    k = int(rng.integers(1, 8))
    load = rng.uniform(80, 400, k)
    alpha = np.radians(rng.uniform(-40, 40, k))
    r = rng.uniform(200, 900, k)
    return FirstHops(r, load, alpha, np.minimum(profile.max_range(load), r), profile)


def test_fast_relaxation_matches_cvxpy_on_random_sectors(profile):
    """Same optimum within 1 % (Clarabel leaves ~0.2 % violations), the fast one feasible.

    It is never worse than a cvxpy solution that is itself feasible.
    """
    rng = np.random.default_rng(42)
    compared = 0
    for _ in range(160):
        hops = random_sector(rng, profile)
        fast = relax(hops, 10.0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            reference = relax_cvx(hops, 10.0)
        assert (fast is None) == (reference is None)
        if fast is None:
            continue
        assert hops.share(fast).sum() <= 1 + 1e-9
        ours, theirs = relaxed_hops(hops, fast), relaxed_hops(hops, reference)
        assert ours == pytest.approx(theirs, rel=1e-2)
        if hops.share(reference).sum() <= 1 + 1e-9:
            assert ours <= theirs * (1 + 1e-6)
        compared += 1
    assert compared >= 60


def test_a_lone_session_takes_its_longest_hop(profile):
    """With one session the sharing constraint only limits the first hop's own capacity."""
    hops = FirstHops(
        np.array([700.0]),
        np.array([450.0]),
        np.array([0.1]),
        np.array([float(profile.max_range(450.0))]),
        profile,
    )
    h = relax(hops, 10.0)
    assert hops.share(h).sum() == pytest.approx(1.0, abs=1e-9) or h[0] == hops.longest[0]


def test_an_overloaded_sector_is_infeasible(profile):
    """Three 600 Mbps sessions cannot share one radio, however short their first hops."""
    hops = FirstHops(np.full(3, 500.0), np.full(3, 600.0), np.zeros(3), np.full(3, 100.0), profile)
    assert relax(hops, 10.0) is None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert relax_cvx(hops, 10.0) is None


def test_the_binding_constraint_is_tight(profile):
    """When the longest hops overload the radio, the optimum uses all of its time."""
    hops = FirstHops(
        np.array([600.0, 650.0]),
        np.array([400.0, 350.0]),
        np.radians([5.0, -10.0]),
        np.array([300.0, 320.0]),
        profile,
    )
    assert hops.share(hops.longest).sum() > 1
    h = relax(hops, 10.0)
    assert hops.share(h).sum() == pytest.approx(1.0, abs=1e-7)


def test_a_capacity_that_first_grows_with_distance_leaks_no_warning(tmp_path, capsys):
    """A capacity that first grows with distance leaks no RuntimeWarning to the user.

    With a positive linear term the capacity peaks away from the UAV; the search starts just
    past the peak. Before, ``log(-C')`` of the rising part reached the user as numpy warnings
    (found by the fuzz harness: the fitted sample profile with ``d = 0.5``).
    """
    root = Path(__file__).resolve().parents[2]
    fitted = tmp_path / "fitted.json"
    csv = root / "instances" / "radios" / "wap60g-sample-measurements.csv"
    assert main(["capacity", "fit", str(csv), "-o", str(fitted)]) == 0
    profile = json.loads(fitted.read_text())
    profile["coefficients"]["d"] = 0.5
    fitted.write_text(json.dumps(profile))
    instance = json.loads((root / "instances" / "paper" / "exp1-near.json").read_text())
    instance["radio_profile"] = {"file": fitted.name}
    (tmp_path / "i.json").write_text(json.dumps(instance))
    capsys.readouterr()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for method in ("two-step", "air-part", "maxcap"):
            assert main(["solve", str(tmp_path / "i.json"), "--method", method, "--quiet"]) == 0
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("margin", [0.0, CAPACITY_MARGIN_MBPS, 50.0])
def test_both_solvers_keep_the_same_capacity_margin(profile, margin):
    """With a margin, both solvers refuse the same sectors and agree on the optimum.

    The sector planner asks for :data:`CAPACITY_MARGIN_MBPS` above each first hop's load; the
    convex form must honour it too, or ``init_deploy="convex"`` would plan other chains.
    """
    rng = np.random.default_rng(7)
    compared = refused = 0
    for _ in range(80):
        hops = random_sector(rng, profile)
        fast, reference = relax(hops, 10.0, margin), relax_cvx(hops, 10.0, margin)
        assert (fast is None) == (reference is None)
        if fast is None:
            refused += 1
            continue
        raw = hops.coefficients()[0] * fast**2 + hops.coefficients()[1] * fast
        need = np.maximum(hops.load, profile.threshold) + margin
        assert np.all(raw + hops.coefficients()[2] >= need - 1e-6)
        assert relaxed_hops(hops, fast) == pytest.approx(relaxed_hops(hops, reference), rel=1e-2)
        compared += 1
    assert compared >= 30 and compared + refused == 80


def test_the_solver_in_use_is_the_one_the_block_names():
    """relaxation_solver() changes the solver inside its block only, and restores it after."""
    calls = []

    def counting(hops, shortest, margin):
        calls.append(margin)
        return relax(hops, shortest, margin)

    assert current_relaxation() is relax
    with relaxation_solver(counting):
        assert current_relaxation() is counting
        with relaxation_solver(relax_cvx):
            assert current_relaxation() is relax_cvx
        assert current_relaxation() is counting
    assert current_relaxation() is relax


def test_the_radial_step_sizes_its_sectors_with_the_chosen_solver(paper_instances):
    """Two-step's sector planner calls the solver of the block, with the capacity margin."""
    calls = []

    def counting(hops, shortest, margin):
        calls.append(margin)
        return relax(hops, shortest, margin)

    with relaxation_solver(counting):
        found = solve(paper_instances["exp1-far"], "two-step")
    assert found.feasible and len(calls) >= 5
    assert set(calls) == {CAPACITY_MARGIN_MBPS}
    assert found.relays == solve(paper_instances["exp1-far"], "two-step").relays


@pytest.mark.parametrize("method", ["two-step", "air-part", "maxcap"])
def test_the_convex_solver_is_a_parameter_of_the_radial_methods(paper_instances, method):
    """init_deploy="convex" runs cvxpy + Clarabel: verified, and recorded in the solution.

    On exp1-far both solvers give the same relays (the roundings agree); the default is not
    recorded, so that solution files stay those of before the parameter.
    """
    instance = paper_instances["exp1-far"]
    convex = solve(instance, method, init_deploy="convex")
    default = solve(instance, method)
    assert convex.feasible and convex.report.feasible
    assert convex.relays == default.relays
    assert convex.to_solution().parameters["init_deploy"] == "convex"
    assert "init_deploy" not in default.to_solution().parameters


def test_an_unknown_solver_is_an_input_error(paper_instances):
    """init_deploy takes multiplier or convex; anything else is refused before any work."""
    with pytest.raises(InputError, match="init_deploy: must be one of"):
        solve(paper_instances["exp1-far"], "two-step", init_deploy="newton")
