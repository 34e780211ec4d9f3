"""Values between the readable Pyomo model and the matrix model's column vector.

A solution read back from any Pyomo solver, and a warm start handed to it, travel as the
column vector of :mod:`skyhaul_opt.formulations.matrix_model`, so that decoding and seeding are
the same on both build paths.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import numpy as np

from skyhaul_opt.formulations.dcr_pyomo import PyomoDCR


def _columns(built: PyomoDCR) -> Iterator[tuple[int, Any, bool]]:
    """(column, Pyomo variable, integral) of every variable, in the matrix model's layout."""
    model, cols = built.model, built.columns
    for index, key in enumerate(built.yaw_keys):
        yield cols.z + index, model.z[key], True
    for index, key in enumerate(built.arc_keys):
        yield cols.x + index, model.x[key], False
    for index, key in enumerate(built.combo_keys):
        yield cols.g + index, model.g[key], False
    if cols.lam is not None:
        yield cols.lam, model.lam, False
    if cols.w is not None:
        for index, key in enumerate(built.arc_keys):
            yield cols.w + index, model.w[key], False
    if cols.v is not None:
        for index, key in enumerate(model.V):
            yield cols.v + index, model.v[key], True


def _value(var: Any) -> float:
    v = var.value
    return 0.0 if v is None or (isinstance(v, float) and math.isnan(v)) else float(v)


def pyomo_values(built: PyomoDCR) -> np.ndarray:
    """The Pyomo solution as a column vector in the matrix model's layout."""
    values = np.zeros(built.columns.count)
    for column, var, _ in _columns(built):
        values[column] = _value(var)
    return values


def set_pyomo_values(built: PyomoDCR, values: np.ndarray) -> None:
    """Load a column vector (a warm start) into the Pyomo variables."""
    for column, var, integral in _columns(built):
        var.value = round(values[column]) if integral else values[column]
