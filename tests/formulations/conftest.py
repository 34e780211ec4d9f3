"""Tiny DCR instances with hand-sized grids, and a reference MILP runner for the tests."""

from __future__ import annotations

import numpy as np
import pytest

from skyhaul_opt.formulations.decode import decode
from skyhaul_opt.formulations.grid import Discretization, GridParameters, uniform_yaws
from skyhaul_opt.formulations.matrix_model import build_matrix_model
from skyhaul_opt.formulations.tables import build_tables
from skyhaul_opt.formulations.variant import Variant
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.mip.highs import SolverSettings, solve_matrix_model
from skyhaul_opt.verifier import verify


def tiny_instance(rng: np.random.Generator, index: int):
    """1-2 apps at 150-420 m, 150-700 Mbps, 2- or 3-radio relays, GS 2 radios or unlimited."""
    apps = []
    count = 1 + index % 2
    base = rng.uniform(0, 360)
    for k in range(count):
        apps.append(
            {
                "id": f"A{k}",
                "r": float(rng.uniform(150, 380)),
                "theta_deg": float(base + k * rng.uniform(20, 100)),
                "demand_mbps": float(rng.uniform(120, 480)),
                "direction": "both" if index % 7 == 3 and k == 0 else "upstream",
            }
        )
        if apps[-1]["direction"] == "both":
            apps[-1]["demand_mbps"] = min(apps[-1]["demand_mbps"], 400.0)
    document = {
        "name": f"tiny-{index}",
        "radio_profile": "wap60g-paper",
        "ground_station": {"radios": "unlimited"} if index % 5 == 4 else {"radios": 2},
        "relays": {"radios": 3 if index % 3 == 0 else 2},
        "applications": apps,
    }
    return instance_from_document(document, source=f"tiny-{index}.json")


def tiny_grid(instance, rng: np.random.Generator, sites: int, yaws: int) -> Discretization:
    """Sites near the GS-app segments (jittered), ``yaws`` uniform yaws per node."""
    points = []
    apps = instance.app_positions
    while len(points) < sites:
        app = apps[len(points) % len(apps)]
        t = rng.uniform(0.25, 0.75)
        normal = np.array([-app[1], app[0]]) / np.hypot(*app)
        point = app * t + normal * rng.uniform(-60, 60)
        gaps = [np.hypot(*(point - q)) for q in [np.zeros(2), *apps, *points]]
        if min(gaps) >= instance.flight.safety_distance:
            points.append(point)
    params = GridParameters(yaw_count=yaws)
    site_yaws = [uniform_yaws(instance.relay_radios, yaws) for _ in points]
    return Discretization(
        sites=np.array(points),
        seeded=np.zeros(len(points), dtype=bool),
        gs_yaws=uniform_yaws(instance.ground_station, yaws),
        site_yaws=site_yaws,
        parameters=params,
    )


def run_milp(
    instance,
    grid,
    target=1.0,
    budget=None,
    splittable=False,
    build="matrix",
    relay_limit=None,
    gs_cost=0.0,
):
    """Solve on a given grid; return (status, objective, configuration, report)."""
    variant = Variant(None if budget is not None else target, budget, splittable, gs_cost)
    limit = budget if budget is not None else relay_limit
    tables = build_tables(instance, grid, variant.target, limit, splittable=splittable)
    model = build_matrix_model(tables, variant, limit)
    if build == "pyomo":
        from skyhaul_opt.formulations.dcr_pyomo import build_pyomo_model
        from skyhaul_opt.formulations.pyomo_backend import solve_pyomo

        outcome = solve_pyomo(
            build_pyomo_model(tables, variant, budget), "highs", SolverSettings(threads=1)
        )
    else:
        outcome = solve_matrix_model(model, SolverSettings(threads=1))
    if outcome.values is None:
        return outcome.status, None, None, None
    configuration, _ = decode(tables, model, variant, outcome.values)
    report = verify(
        instance, configuration, target=0.0 if budget is not None else target, fairness=False
    )
    return outcome.status, outcome.objective, configuration, report


@pytest.fixture
def rng():
    """A fixed random generator."""
    return np.random.default_rng(20261213)


@pytest.fixture(scope="session")
def make_tiny_instance():
    """``tiny_instance(rng, index)``."""
    return tiny_instance


@pytest.fixture(scope="session")
def make_tiny_grid():
    """``tiny_grid(instance, rng, sites, yaws)``."""
    return tiny_grid


@pytest.fixture(scope="session")
def milp_on_grid():
    """``run_milp(instance, grid, target, budget, splittable, build, relay_limit)``."""
    return run_milp
