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

import importlib
from typing import TYPE_CHECKING, Any

# The public names and the modules they live in: imported on first use (PEP 562), so that
# ``import skyhaul_opt`` and the command line, which needs only part of the package, stay fast.
_EXPORTS = {
    "ControllerParams": "skyhaul_opt.adaptation.params",
    "Replay": "skyhaul_opt.adaptation.replay",
    "Scenario": "skyhaul_opt.adaptation.model",
    "read_scenario": "skyhaul_opt.adaptation.read",
    "replay": "skyhaul_opt.adaptation.replay",
    "write_replay": "skyhaul_opt.adaptation.outputs",
    "Configuration": "skyhaul_opt.configuration",
    "NodePose": "skyhaul_opt.configuration",
    "PathShare": "skyhaul_opt.configuration",
    "Solution": "skyhaul_opt.configuration",
    "read_solution": "skyhaul_opt.configuration",
    "write_solution": "skyhaul_opt.configuration",
    "InfeasibleInstanceError": "skyhaul_opt.errors",
    "InputError": "skyhaul_opt.errors",
    "NoSolutionError": "skyhaul_opt.errors",
    "ProvenInfeasibleError": "skyhaul_opt.errors",
    "SkyhaulError": "skyhaul_opt.errors",
    "TargetNotMetError": "skyhaul_opt.errors",
    "GridParameters": "skyhaul_opt.formulations.grid",
    "MilpParams": "skyhaul_opt.formulations.params",
    "MilpSteinerParams": "skyhaul_opt.formulations.params",
    "AirPartParams": "skyhaul_opt.heuristics.params",
    "LnsParams": "skyhaul_opt.heuristics.params",
    "MaxCapParams": "skyhaul_opt.heuristics.params",
    "MinDroneParams": "skyhaul_opt.heuristics.params",
    "SteinerMstParams": "skyhaul_opt.heuristics.params",
    "TwoStepParams": "skyhaul_opt.heuristics.params",
    "Instance": "skyhaul_opt.instance",
    "instance_document": "skyhaul_opt.instance",
    "read_instance": "skyhaul_opt.instance",
    "write_instance": "skyhaul_opt.instance",
    "DEFAULT_METHOD": "skyhaul_opt.methods",
    "METHODS": "skyhaul_opt.methods",
    "Method": "skyhaul_opt.methods",
    "MigrationPlan": "skyhaul_opt.migration",
    "plan_migration": "skyhaul_opt.migration",
    "read_plan": "skyhaul_opt.migration",
    "write_plan": "skyhaul_opt.migration",
    "MissionOptions": "skyhaul_opt.missions",
    "export_missions": "skyhaul_opt.missions",
    "write_export": "skyhaul_opt.missions",
    "Params": "skyhaul_opt.params",
    "plot_capacity_surface": "skyhaul_opt.plotting",
    "plot_network": "skyhaul_opt.plotting",
    "Result": "skyhaul_opt.result",
    "Status": "skyhaul_opt.result",
    "solve": "skyhaul_opt.solving",
    "BaselineStatistics": "skyhaul_opt.statistics",
    "MilpStatistics": "skyhaul_opt.statistics",
    "RadialStatistics": "skyhaul_opt.statistics",
    "SearchStatistics": "skyhaul_opt.statistics",
    "Statistics": "skyhaul_opt.statistics",
    "Tolerances": "skyhaul_opt.verifier",
    "VerificationReport": "skyhaul_opt.verifier",
    "verify": "skyhaul_opt.verifier",
    "WorkLimitError": "skyhaul_opt.workload",
    "WorkLimits": "skyhaul_opt.workload",
}

if TYPE_CHECKING:
    from skyhaul_opt.adaptation.model import Scenario
    from skyhaul_opt.adaptation.outputs import write_replay
    from skyhaul_opt.adaptation.params import ControllerParams
    from skyhaul_opt.adaptation.read import read_scenario
    from skyhaul_opt.adaptation.replay import Replay, replay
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


def __getattr__(name: str) -> Any:
    """A public name, imported from its module on first use."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'skyhaul_opt' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))


__all__ = [
    "DEFAULT_METHOD",
    "METHODS",
    "AirPartParams",
    "BaselineStatistics",
    "Configuration",
    "ControllerParams",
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
    "Replay",
    "Result",
    "Scenario",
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
    "read_scenario",
    "read_solution",
    "replay",
    "solve",
    "verify",
    "write_export",
    "write_instance",
    "write_plan",
    "write_replay",
    "write_solution",
]
