"""Fixtures: the paper's experiment 3 migration and an initial deployment, as plan files."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import pytest

from skyhaul_opt import solve
from skyhaul_opt.adaptation.world import with_applications_at
from skyhaul_opt.instance import read_instance
from skyhaul_opt.migration import plan_migration, read_plan, write_plan
from skyhaul_opt.missions import MissionOptions, export_missions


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


@pytest.fixture(scope="session")
def paradise_plans(tmp_path_factory):
    """Two large plans with exp3's geodetic origin, as ``{name: (instance, plan file)}``.

    A 10-application paradise instance's launch from the ground (61 vehicles) and a migration
    after every application moved 40 m out (66 vehicles).
    """
    root = Path(__file__).resolve().parents[2]
    origin = json.loads((root / "instances" / "paper" / "exp3-after.json").read_text())["origin"]
    folder = tmp_path_factory.mktemp("paradise")
    document = json.loads(
        (root / "instances" / "paradise" / "paradise-z01-t01-a10.json").read_text()
    )
    document["origin"] = origin
    (folder / "before.json").write_text(json.dumps(document))
    moved = copy.deepcopy(document)
    for app in moved["applications"]:
        if "r" in app:
            app["r"] += 40.0
        else:
            scale = (math.hypot(app["x"], app["y"]) + 40.0) / math.hypot(app["x"], app["y"])
            app["x"], app["y"] = app["x"] * scale, app["y"] * scale
    (folder / "after.json").write_text(json.dumps(moved))
    before, after = read_instance(folder / "before.json"), read_instance(folder / "after.json")
    first, second = _two_step(before), _two_step(after)
    write_plan(plan_migration(before, None, first), folder / "launch.json")
    write_plan(
        plan_migration(after, with_applications_at(first, after), second), folder / "move.json"
    )
    return {
        "paradise-10 launch": (before, read_plan(folder / "launch.json")),
        "paradise-10 migration": (after, read_plan(folder / "move.json")),
    }


@pytest.fixture(scope="session")
def timing_plans(exp3, paradise_plans):
    """exp3's migration and launch and the two paradise plans, as ``{name: (instance, plan)}``."""
    instance, migration, ground = exp3
    return {
        "exp3 migration": (instance, migration),
        "exp3 launch": (instance, ground),
        **paradise_plans,
    }


@pytest.fixture(scope="session")
def default_export(timing_plans):
    """``export(name, firmware)``: that plan's ``.plan`` export at the firmware's defaults.

    Each is made once per session (a 61-vehicle export re-flies every start skew, about 10 s
    here) and only read by the tests that share it.
    """
    made = {}

    def export(name, firmware):
        if (name, firmware) not in made:
            instance, plan = timing_plans[name]
            made[name, firmware] = export_missions(instance, plan, "plan", MissionOptions(firmware))
        return made[name, firmware]

    return export
