"""The public API: the notebook snippet of issue 13, help(sk.solve), Result and Status."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import matplotlib
import pytest

import skyhaul_opt as sk
from skyhaul_opt.params import flat_fields

matplotlib.use("Agg")
ROOT = Path(__file__).resolve().parents[1]


def test_the_notebook_snippet_runs_as_written(monkeypatch):
    """The README's snippet, from the repository root: solve, then relays, lambda and a plot."""
    monkeypatch.chdir(ROOT)
    inst = sk.read_instance("instances/paper/exp1-far.json")
    res = sk.solve(inst, method="two-step", target_lambda=0.75)
    relays, lam, ax = res.relays, res.lam, res.plot()
    assert res.status is sk.Status.FEASIBLE and res.feasible
    assert relays == res.configuration.relay_count and lam >= 0.75 - 1e-9
    assert ax.get_lines() or ax.collections  # something was drawn


def test_solve_is_the_function_and_every_name_in_all_exists():
    """``from skyhaul_opt import solve`` is the function; ``__all__`` names only real objects."""
    from skyhaul_opt import solve

    assert callable(solve) and solve.__module__ == "skyhaul_opt.solving"
    missing = [name for name in sk.__all__ if not hasattr(sk, name)]
    assert missing == []
    for name in ("read_instance", "verify", "plan_migration", "export_missions", "plot_network"):
        assert name in sk.__all__


def test_help_documents_every_method_and_parameter():
    """``help(sk.solve)`` names every registered method and each of its parameters."""
    doc = sk.solve.__doc__
    checked = 0
    for name, entry in sk.METHODS.items():
        assert f"    {name} ({entry.params.__name__})" in doc
        for path, _ in flat_fields(entry.params):
            assert f"        {'.'.join(path)}" in doc
            checked += 1
    assert checked >= 30  # the registry has 8 methods and about 40 parameters


def test_a_result_is_frozen_and_says_why_a_target_is_not_met():
    """Below the target the result keeps the best verified configuration and its reason."""
    inst = sk.read_instance(ROOT / "instances/paper/exp1-far.json")
    res = sk.solve(inst, "min-drone", target_lambda=1.0)
    assert res.status is sk.Status.NO_SOLUTION and not res.feasible
    assert res.configuration is None and res.relays is None and res.lam is None
    assert "min-drone" in res.message and "\n" not in res.message
    with pytest.raises(sk.NoSolutionError, match="verifier rejects"):
        res.raise_for_status()
    with pytest.raises(sk.NoSolutionError):
        res.plot()
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.status = sk.Status.FEASIBLE  # type: ignore[misc]


def test_keywords_and_params_objects_set_the_same_run():
    """A ``Params`` object and the same values as keywords give the same configuration."""
    inst = sk.read_instance(ROOT / "instances/paper/exp2.json")
    by_keywords = sk.solve(inst, "two-step", yaw_step_deg=5.0, refine=False)
    by_object = sk.solve(inst, "two-step", params=sk.TwoStepParams(yaw_step_deg=5.0, refine=False))
    assert (
        by_keywords.params == by_object.params == sk.TwoStepParams(yaw_step_deg=5.0, refine=False)
    )
    assert by_keywords.configuration == by_object.configuration


def test_unknown_keywords_and_wrong_params_name_what_is_accepted():
    """An unknown parameter is an InputError listing the method's parameters."""
    inst = sk.read_instance(ROOT / "instances/paper/exp1-near.json")
    with pytest.raises(sk.InputError, match=r"ring_step: is not a parameter .*accepted: budget"):
        sk.solve(inst, "two-step", ring_step=3)
    with pytest.raises(sk.InputError, match="two-step takes TwoStepParams, got MaxCapParams"):
        sk.solve(inst, "two-step", params=sk.MaxCapParams())
    with pytest.raises(sk.InputError, match="target_lambda: must lie in"):
        sk.solve(inst, "two-step", target_lambda=1.5)


def test_the_milp_result_has_typed_statistics_and_its_summary_names_the_grid():
    """A proven MILP optimum: status optimal, bound and time split typed, grid in the summary.

    Seeded by two-step (the default), so HiGHS has only the bound to prove.
    """
    inst = sk.read_instance(ROOT / "instances/paper/exp1-near.json")
    res = sk.solve(inst, "milp")
    assert res.status is sk.Status.OPTIMAL and res.relays == 1
    stats = res.statistics
    assert isinstance(stats, sk.MilpStatistics)
    assert stats.bound == 1 and stats.proven_optimal is True and stats.grid["kind"] == "polar"
    assert stats.record["status"] == "optimal"
    summary = res.summary()
    assert "optimal on its grid (proven)" in summary and "grid      polar rings 50 m" in summary


def test_read_instance_takes_a_dict():
    """An instance document in memory reads like its file (errors name ``<dict>``)."""
    from skyhaul_opt.fileio import read_json

    document = read_json(ROOT / "instances/paper/exp1-far.json")
    assert (
        sk.read_instance(document).applications
        == sk.read_instance(ROOT / "instances/paper/exp1-far.json").applications
    )
    document["applications"] = "none"
    with pytest.raises(sk.InputError, match=r"^<dict>: applications"):
        sk.read_instance(document)


def test_to_solution_is_the_file_record(tmp_path):
    """``to_solution()`` is what a solution file holds; reading it back gives the configuration."""
    inst = sk.read_instance(ROOT / "instances/paper/exp1-near.json")
    res = sk.solve(inst, "two-step")
    sk.write_solution(res.to_solution(), tmp_path / "s.json")
    assert sk.read_solution(tmp_path / "s.json").configuration == res.configuration


def test_the_milp_reports_its_model_through_logging(caplog):
    """Without a ``log`` callable, the MILP's model line goes to the ``skyhaul_opt.milp`` logger."""
    import logging

    inst = sk.read_instance(ROOT / "instances/paper/exp1-near.json")
    with caplog.at_level(logging.INFO, logger="skyhaul_opt"):
        sk.solve(inst, "milp")
    lines = [r.getMessage() for r in caplog.records if r.name == "skyhaul_opt.milp"]
    assert any(line.startswith("model: ") and "sites" in line for line in lines), lines
