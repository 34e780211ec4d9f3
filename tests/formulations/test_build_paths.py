"""The Pyomo model and the matrix model are the same program: same optimum, same checks."""

from __future__ import annotations

import numpy as np
import pyomo.environ as pyo
import pytest

from skyhaul_opt.formulations.dcr_pyomo import build_pyomo_model
from skyhaul_opt.formulations.dcr_pyomo_values import pyomo_values
from skyhaul_opt.formulations.matrix_model import build_matrix_model
from skyhaul_opt.formulations.tables import build_tables
from skyhaul_opt.formulations.variant import Variant


@pytest.mark.parametrize("index", range(10))
def test_both_build_paths_give_the_same_optimum(
    index, make_tiny_instance, make_tiny_grid, milp_on_grid
):
    """Min relays (or max lambda with a budget) agree between Pyomo/APPSI and highspy."""
    rng = np.random.default_rng(3000 + index)
    instance = make_tiny_instance(rng, index)
    grid = make_tiny_grid(instance, rng, 7, 3)
    kwargs = {"budget": 1} if index % 3 == 2 else {"target": 1.0, "relay_limit": 2}
    matrix = milp_on_grid(instance, grid, build="matrix", **kwargs)
    pyomo = milp_on_grid(instance, grid, build="pyomo", **kwargs)
    assert matrix[0] == pyomo[0]
    if matrix[1] is None:
        assert pyomo[1] is None
        return
    assert pyomo[1] == pytest.approx(matrix[1], abs=1e-6)
    assert pyomo[3].feasible and matrix[3].feasible


def test_both_paths_have_the_same_size(make_tiny_instance, make_tiny_grid):
    """Same number of variables and constraints (Pyomo counts equality rows once)."""
    rng = np.random.default_rng(4)
    instance = make_tiny_instance(rng, 1)
    grid = make_tiny_grid(instance, rng, 7, 3)
    for variant in (Variant(1.0), Variant(None, budget=1), Variant(1.0, splittable=True)):
        limit = 1 if variant.budget else None
        tables = build_tables(instance, grid, variant.target, limit, splittable=variant.splittable)
        matrix = build_matrix_model(tables, variant)
        built = build_pyomo_model(tables, variant)
        model = built.model
        variables = sum(1 for _ in model.component_data_objects(pyo.Var))
        constraints = sum(1 for _ in model.component_data_objects(pyo.Constraint, active=True))
        assert variables == matrix.shape[1]
        assert constraints == matrix.shape[0]
        assert len(pyomo_values(built)) == matrix.shape[1]
