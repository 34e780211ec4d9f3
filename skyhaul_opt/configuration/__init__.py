"""Configurations (positions, yaws, routes) and solution files."""

from skyhaul_opt.configuration.files import (
    configuration_document,
    read_solution,
    solution_document,
    solution_from_document,
    write_solution,
)
from skyhaul_opt.configuration.model import (
    Configuration,
    NodePose,
    PathShare,
    Solution,
    SolverOutput,
    default_ground_station,
)

__all__ = [
    "Configuration",
    "NodePose",
    "PathShare",
    "Solution",
    "SolverOutput",
    "configuration_document",
    "default_ground_station",
    "read_solution",
    "solution_document",
    "solution_from_document",
    "write_solution",
]
