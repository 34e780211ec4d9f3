"""Exact formulations: the DCR MILP (Pyomo model and matrix fast path), grid Steiner bound.

Data flow: :mod:`.grid` (sites, yaws) -> :mod:`.tables` (links, yaw pairs, radios, arcs) ->
:mod:`.matrix_model` or :mod:`.dcr_pyomo` -> :mod:`skyhaul_opt.mip.highs` or
:mod:`.pyomo_backend` -> :mod:`.decode` -> the verifier (:mod:`.milp` runs the whole chain).
"""

from skyhaul_opt.formulations.grid import Discretization, GridParameters, discretize
from skyhaul_opt.formulations.milp import MilpOptions, solve_milp
from skyhaul_opt.formulations.steiner import grid_steiner, solve_milp_steiner

__all__ = [
    "Discretization",
    "GridParameters",
    "MilpOptions",
    "discretize",
    "grid_steiner",
    "solve_milp",
    "solve_milp_steiner",
]
