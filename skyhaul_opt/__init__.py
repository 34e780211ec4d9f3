"""skyhaul_opt: plan and re-plan an airborne 60 GHz mmWave UAV backhaul.

The public API, for notebooks and scripts::

    import skyhaul_opt as sk
    inst = sk.read_instance("instances/paper/exp1-far.json")
    res = sk.solve(inst, method="two-step", target_lambda=0.75)
    res.relays, res.lam, res.plot()

Data flows through the subpackages in this order::

    instance file -> instance/ (typed Instance) -> heuristics/, formulations/ (solvers)
      -> configuration/ (Configuration, Solution) -> verifier/ (VerificationReport)
      -> solving (solve, Result) -> migration/, missions/ (plans, mission files)
      -> plotting/, cli/ (reports, pictures, files)
"""

__version__ = "0.1.0"

from skyhaul_opt.configuration import (
    Configuration,
    NodePose,
    PathShare,
    Solution,
    read_solution,
    write_solution,
)
from skyhaul_opt.errors import (
    InfeasibleInstanceError,
    InputError,
    NoSolutionError,
    ProvenInfeasibleError,
    SkyhaulError,
    TargetNotMetError,
)
from skyhaul_opt.formulations.grid import GridParameters
from skyhaul_opt.formulations.params import MilpParams, MilpSteinerParams
from skyhaul_opt.heuristics.params import (
    AirPartParams,
    LnsParams,
    MaxCapParams,
    MinDroneParams,
    SteinerMstParams,
    TwoStepParams,
)
from skyhaul_opt.instance import Instance, instance_document, read_instance, write_instance
from skyhaul_opt.methods import DEFAULT_METHOD, METHODS, Method
from skyhaul_opt.migration import MigrationPlan, plan_migration, read_plan, write_plan
from skyhaul_opt.missions import MissionOptions, export_missions, write_export
from skyhaul_opt.params import Params
from skyhaul_opt.plotting import plot_capacity_surface, plot_network
from skyhaul_opt.result import Result, Status
from skyhaul_opt.solving import solve
from skyhaul_opt.statistics import (
    BaselineStatistics,
    MilpStatistics,
    RadialStatistics,
    SearchStatistics,
    Statistics,
)
from skyhaul_opt.verifier import Tolerances, VerificationReport, verify
from skyhaul_opt.workload import WorkLimitError, WorkLimits

__all__ = [
    "DEFAULT_METHOD",
    "METHODS",
    "AirPartParams",
    "BaselineStatistics",
    "Configuration",
    "GridParameters",
    "InfeasibleInstanceError",
    "InputError",
    "Instance",
    "LnsParams",
    "MaxCapParams",
    "Method",
    "MigrationPlan",
    "MilpParams",
    "MilpStatistics",
    "MilpSteinerParams",
    "MinDroneParams",
    "MissionOptions",
    "NoSolutionError",
    "NodePose",
    "Params",
    "PathShare",
    "ProvenInfeasibleError",
    "RadialStatistics",
    "Result",
    "SearchStatistics",
    "SkyhaulError",
    "Solution",
    "Statistics",
    "Status",
    "SteinerMstParams",
    "TargetNotMetError",
    "Tolerances",
    "TwoStepParams",
    "VerificationReport",
    "WorkLimitError",
    "WorkLimits",
    "__version__",
    "export_missions",
    "instance_document",
    "plan_migration",
    "plot_capacity_surface",
    "plot_network",
    "read_instance",
    "read_plan",
    "read_solution",
    "solve",
    "verify",
    "write_export",
    "write_instance",
    "write_plan",
    "write_solution",
]
