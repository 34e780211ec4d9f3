"""Heuristics and baselines: Solve_Orient and MinDrone (the paper's field baseline)."""

from skyhaul_opt.heuristics.min_drone import solve_min_drone
from skyhaul_opt.heuristics.solve_orient import (
    Orientation,
    evaluate_orientation,
    orientation_lambda,
    solve_orient,
)

__all__ = [
    "Orientation",
    "evaluate_orientation",
    "orientation_lambda",
    "solve_min_drone",
    "solve_orient",
]
