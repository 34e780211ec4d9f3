"""Fixtures: the paper's experiment 3 configurations, and random separated migrations."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from skyhaul_opt import solve
from skyhaul_opt.configuration.model import Configuration, NodePose, default_ground_station
from skyhaul_opt.instance.model import AltitudeBand

MAX_VEHICLES = 30  # per migration, the GS included


def _two_step(instance):
    """two-step's verified configuration at lambda 1 (raises when it does not reach it)."""
    result = solve(instance, "two-step")
    result.raise_for_status()
    return result.configuration


@pytest.fixture(scope="session")
def exp3_configurations(paper_instances):
    """(instance after, configuration before, configuration after), by two-step.

    The same construction as ``tests/missions/conftest.py``: the paper's experiment 3, where
    the relay serving APP1 is re-purposed for APP2 while the applications swap sides.
    """
    old = _two_step(paper_instances["exp3-before"])
    new = _two_step(paper_instances["exp3-after"])
    return paper_instances["exp3-after"], old, new


@pytest.fixture(scope="session")
def wide_instance(paper_instances):
    """exp3-after with a tall altitude band (20-500 m, 14 m layers), room for 30 colours.

    The planner only reads the instance's altitude band, flight parameters and names.
    """
    return dataclasses.replace(
        paper_instances["exp3-after"], altitude=AltitudeBand(60.0, 14.0, 20.0, 500.0, 2.0)
    )


def _separated_points(rng, count, extent, forbidden, safety, grid):
    """``count`` points in ``[-extent, extent]^2``, ``safety`` apart and from ``forbidden``.

    With ``grid``, on the lattice of spacing ``safety``: ties, collinear tracks, and
    separations exactly at the safety distance.
    """
    taken = np.array(forbidden, dtype=float).reshape(-1, 2)
    found = []
    cells = int(extent // safety)
    for _ in range(200_000):
        if len(found) == count:
            return found
        if grid:
            point = rng.integers(-cells, cells + 1, size=2) * safety
        else:
            point = rng.uniform(-extent, extent, size=2)
        if len(taken) == 0 or np.min(np.hypot(*(taken - point).T)) >= safety:
            taken = np.vstack([taken, point])
            found.append(point)
    raise AssertionError(f"could not place {count} separated points in +-{extent} m")


def _configuration(rng, relays, apps, extent, forbidden, safety, grid):
    points = _separated_points(rng, relays + apps, extent, forbidden, safety, grid)

    def yaw():
        return float(rng.uniform(-np.pi, np.pi))

    return Configuration(
        default_ground_station(yaw()),
        tuple(NodePose(f"R{i}", *points[i], yaw()) for i in range(relays)),
        tuple(NodePose(f"APP{k}", *points[relays + k], yaw()) for k in range(apps)),
        {},
    )


@pytest.fixture(scope="session")
def random_migration(wide_instance):
    """A factory ``rng -> (old, new, depot)`` of random migrations with at most 30 vehicles.

    Old and new configurations keep every UAV at least the safety distance from every other
    and from the GS at the origin; they may crowd the depot (the planner must then find slots
    clear of them, see ``test_plan.py::test_a_relay_beside_a_depot_slot_*``). One migration
    in ten is an
    initial deployment (``old`` is ``None``); three in ten put every UAV on a lattice of
    spacing equal to the safety distance.
    """
    safety = wide_instance.flight.safety_distance

    def make(rng, max_vehicles=MAX_VEHICLES, extents=(60.0, 150.0, 400.0)):
        size = int(rng.integers(1, max_vehicles))  # UAVs besides the GS
        apps = int(rng.integers(0, min(size, 4) + 1))
        relays_old = int(rng.integers(0, size - apps + 1))
        relays_new = int(rng.integers(0, size - apps + 1))
        grid = bool(rng.random() < 0.3)
        extent = 80.0 if grid else float(rng.choice(extents))
        if rng.random() < 0.8:
            depot = (0.0, 0.0)
        else:  # another depot, anywhere near the configurations
            depot = (float(rng.uniform(-extent, extent)), float(rng.uniform(-extent, extent)))
        forbidden = [(0.0, 0.0)]
        old = None
        if rng.random() >= 0.1:
            old = _configuration(rng, relays_old, apps, extent, forbidden, safety, grid)
        new = _configuration(rng, relays_new, apps, extent, forbidden, safety, grid)
        return old, new, depot

    return make
