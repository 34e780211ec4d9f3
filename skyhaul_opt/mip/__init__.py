"""Generic MILP plumbing: matrix models from row blocks, binary programs, HiGHS, model files.

Used by the DCR formulation (:mod:`skyhaul_opt.formulations`), the grid Steiner bound and the
migration's conflict colouring, each with a column layout of its own. Nothing here knows
about UAVs.
"""

from skyhaul_opt.mip.binary import BinaryProgram
from skyhaul_opt.mip.highs import MilpOutcome, SolverSettings, solve_matrix_model, to_highs_lp
from skyhaul_opt.mip.model import MatrixModel, RowBlocks

__all__ = [
    "BinaryProgram",
    "MatrixModel",
    "MilpOutcome",
    "RowBlocks",
    "SolverSettings",
    "solve_matrix_model",
    "to_highs_lp",
]
