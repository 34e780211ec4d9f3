"""Fixtures: the paper's experiment 3 migration and an initial deployment, as plan files."""

from __future__ import annotations

import pytest

from skyhaul_opt import solve
from skyhaul_opt.migration import plan_migration, read_plan, write_plan


def _two_step(instance):
    """two-step's verified configuration at lambda 1 (raises when it does not reach it)."""
    result = solve(instance, "two-step")
    result.raise_for_status()
    return result.configuration


@pytest.fixture(scope="session")
def exp3_configurations(paper_instances):
    """(instance after, configuration before, configuration after), by two-step."""
    old = _two_step(paper_instances["exp3-before"])
    new = _two_step(paper_instances["exp3-after"])
    return paper_instances["exp3-after"], old, new


@pytest.fixture(scope="session")
def exp3(exp3_configurations, tmp_path_factory):
    """(instance after, plan file of exp3 before -> after, plan file of a from-ground start)."""
    after, old, new = exp3_configurations
    folder = tmp_path_factory.mktemp("plans")
    write_plan(plan_migration(after, old, new), folder / "migration.json")
    write_plan(plan_migration(after, None, new), folder / "ground.json")
    return after, read_plan(folder / "migration.json"), read_plan(folder / "ground.json")
