"""Solve the Pyomo DCR model with HiGHS (APPSI, warm-startable) or any solver Pyomo knows.

HiGHS is reached in memory through Pyomo's APPSI interface, which honours warm starts
(DESIGN §8: the HiGHS log confirms "MIP start solution is feasible"). Other solvers (gurobi,
cplex, scip, cbc, ...) go through ``pyomo.environ.SolverFactory`` when installed.
"""

from __future__ import annotations

import time

import numpy as np
import pyomo.environ as pyo
from pyomo.opt import SolverStatus, TerminationCondition

from skyhaul_opt.errors import InputError
from skyhaul_opt.formulations.dcr_pyomo import PyomoDCR
from skyhaul_opt.formulations.dcr_pyomo_values import pyomo_values, set_pyomo_values
from skyhaul_opt.mip.highs import MilpOutcome, SolverSettings, _state

# Option names of common solvers for time limit, relative gap and threads.
_OPTION_NAMES = {
    "gurobi": ("TimeLimit", "MIPGap", "Threads"),
    "gurobi_direct": ("TimeLimit", "MIPGap", "Threads"),
    "gurobi_persistent": ("TimeLimit", "MIPGap", "Threads"),
    "cplex": ("timelimit", "mipgap", "threads"),
    "cplex_direct": ("timelimit", "mipgap", "threads"),
    "cbc": ("seconds", "ratioGap", "threads"),
    "scip": ("limits/time", "limits/gap", "parallel/maxnthreads"),
    "glpk": ("tmlim", "mipgap", None),
}


def solve_pyomo(
    built: PyomoDCR, solver: str, settings: SolverSettings, start: np.ndarray | None = None
) -> MilpOutcome:
    """Solve a Pyomo DCR model.

    Parameters
    ----------
    built
        The model.
    solver
        ``"highs"`` (APPSI) or the name of another Pyomo solver.
    settings
        Limits and switches.
    start
        A warm start in the matrix model's column layout.

    Returns
    -------
    MilpOutcome
        Values in the matrix model's column layout.

    Raises
    ------
    InputError
        When the solver is not installed.
    """
    if start is not None:
        set_pyomo_values(built, start)
    if solver == "highs":
        return _solve_appsi_highs(built, settings, start is not None)
    return _solve_factory(built, solver, settings, start is not None)


def _solve_appsi_highs(built: PyomoDCR, settings: SolverSettings, warm: bool) -> MilpOutcome:
    from pyomo.contrib.appsi.base import TerminationCondition as Appsi
    from pyomo.contrib.appsi.solvers.highs import Highs

    model = built.model
    opt = Highs()
    opt.config.stream_solver = settings.log
    opt.config.load_solution = False
    opt.config.warmstart = warm
    if settings.time_limit is not None:
        opt.config.time_limit = settings.time_limit
    if settings.mip_gap is not None:
        opt.config.mip_gap = settings.mip_gap
    if settings.threads is not None:
        if _state["threads"] not in (None, settings.threads):
            import highspy

            highspy.Highs.resetGlobalScheduler(True)
        _state["threads"] = settings.threads
        opt.highs_options = {"threads": settings.threads}
    begin = time.perf_counter()
    opt.set_instance(model)
    handoff = time.perf_counter() - begin
    begin = time.perf_counter()
    result = opt.solve(model)
    elapsed = time.perf_counter() - begin
    condition = result.termination_condition
    status = {
        Appsi.optimal: "optimal",
        Appsi.maxTimeLimit: "time_limit",
        Appsi.infeasible: "infeasible",
        Appsi.infeasibleOrUnbounded: "infeasible",
    }.get(condition, str(condition).split(".")[-1])
    found = result.best_feasible_objective is not None
    values = None
    if found:
        result.solution_loader.load_vars()
        values = pyomo_values(built)
    objective = result.best_feasible_objective
    bound = result.best_objective_bound
    bound = float(bound) if bound is not None and np.isfinite(bound) else None
    gap = _gap(objective, bound) if found else None
    return MilpOutcome(status, values, objective, bound, gap, handoff, elapsed)


def _solve_factory(built: PyomoDCR, solver: str, settings: SolverSettings, warm: bool):
    opt = pyo.SolverFactory(solver)
    if opt is None or not opt.available(exception_flag=False):
        raise InputError(
            "<argument>", "solver", f'solver "{solver}" is not installed or not known to Pyomo'
        )
    names = _OPTION_NAMES.get(solver, (None, None, None))
    for name, value in zip(
        names, (settings.time_limit, settings.mip_gap, settings.threads), strict=True
    ):
        if name is not None and value is not None:
            opt.options[name] = value
    kwargs = {"tee": settings.log, "load_solutions": False}
    if warm and getattr(opt, "warm_start_capable", lambda: False)():
        kwargs["warmstart"] = True
    begin = time.perf_counter()
    results = opt.solve(built.model, **kwargs)
    elapsed = time.perf_counter() - begin
    condition = results.solver.termination_condition
    status = {
        TerminationCondition.optimal: "optimal",
        TerminationCondition.maxTimeLimit: "time_limit",
        TerminationCondition.infeasible: "infeasible",
    }.get(condition, str(condition))
    values = objective = None
    if len(results.solution) and results.solver.status != SolverStatus.error:
        built.model.solutions.load_from(results)
        values = pyomo_values(built)
        objective = pyo.value(next(built.model.component_data_objects(pyo.Objective)))
    sense_min = next(built.model.component_data_objects(pyo.Objective)).sense == pyo.minimize
    bound = results.problem.lower_bound if sense_min else results.problem.upper_bound
    bound = float(bound) if bound is not None and np.isfinite(float(bound)) else None
    gap = _gap(objective, bound) if objective is not None else None
    return MilpOutcome(status, values, objective, bound, gap, 0.0, elapsed)


def _gap(objective: float | None, bound: float | None) -> float | None:
    if objective is None or bound is None:
        return None
    return abs(objective - bound) / max(abs(objective), 1e-10)
