"""Solve a :class:`~.model.MatrixModel` with HiGHS through highspy.

HiGHS keeps one thread scheduler per process; changing the thread count between solves
fails unless the scheduler is reset first (DESIGN §8), which this module does.
"""

from __future__ import annotations

import contextlib
import os
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import cast

import highspy
import numpy as np

from skyhaul_opt.mip.model import MatrixModel
from skyhaul_opt.safe_output import atomic_write_with

# HiGHS keeps one global thread scheduler, sized by the first run; a run asking for another
# thread count (None: HiGHS's default) must reset it, or HiGHS refuses to solve
_state: dict = {"used": False, "threads": None}


@dataclass(frozen=True)
class SolverSettings:
    """Limits and switches of a MILP solve.

    Parameters
    ----------
    time_limit
        Seconds; ``None`` for no limit.
    mip_gap
        Relative gap at which to stop; ``None`` for the solver's default.
    threads
        Solver threads; ``None`` for the solver's default.
    log
        Print the solver's progress log.
    """

    time_limit: float | None = None
    mip_gap: float | None = None
    threads: int | None = None
    log: bool = False


@dataclass
class MilpOutcome:
    """What a MILP solve gave.

    Attributes
    ----------
    status
        ``"optimal"``, ``"time_limit"``, ``"infeasible"`` or another solver status.
    values
        The best solution found (column values), or ``None``.
    objective
        Its objective in the model's own sense (relays, or lambda), or ``None``.
    bound
        The best bound on the objective, or ``None``.
    gap
        Relative gap between them, or ``None``.
    handoff_seconds, solve_seconds
        Time to pass the model to the solver, and to solve it.
    warm_start_accepted
        Whether the solver accepted the warm start (``None`` when none was given).
    """

    status: str
    values: np.ndarray | None
    objective: float | None
    bound: float | None
    gap: float | None
    handoff_seconds: float
    solve_seconds: float
    nodes: int | None = None
    warm_start_accepted: bool | None = None


@contextlib.contextmanager
def _silenced_stdout() -> Iterator[None]:
    """Hide what C++ code writes to stdout (HiGHS prints a banner on first use)."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def new_highs(settings: SolverSettings) -> highspy.Highs:
    """A configured HiGHS instance (the thread scheduler reset when the count changes)."""
    if _state["used"] and settings.threads != _state["threads"]:
        highspy.Highs.resetGlobalScheduler(True)
    _state["used"], _state["threads"] = True, settings.threads
    if settings.log:
        solver = highspy.Highs()
    else:
        with _silenced_stdout():
            solver = highspy.Highs()
    solver.setOptionValue("output_flag", bool(settings.log))
    if settings.time_limit is not None:
        solver.setOptionValue("time_limit", float(settings.time_limit))
    if settings.mip_gap is not None:
        solver.setOptionValue("mip_rel_gap", float(settings.mip_gap))
    if settings.threads is not None:
        solver.setOptionValue("threads", int(settings.threads))
    return solver


def to_highs_lp(model: MatrixModel) -> highspy.HighsLp:
    """The model as a ``HighsLp`` (column-wise matrix, infinities mapped)."""
    lp = highspy.HighsLp()
    rows, cols = model.shape
    lp.num_col_, lp.num_row_ = cols, rows
    inf = highspy.kHighsInf
    lp.col_cost_ = model.cost
    lp.col_lower_ = model.lower
    lp.col_upper_ = model.upper
    lp.row_lower_ = np.where(np.isneginf(model.row_lower), -inf, model.row_lower)
    lp.row_upper_ = np.where(np.isposinf(model.row_upper), inf, model.row_upper)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = model.matrix.indptr
    lp.a_matrix_.index_ = model.matrix.indices
    lp.a_matrix_.value_ = model.matrix.data
    kinds = (highspy.HighsVarType.kContinuous, highspy.HighsVarType.kInteger)
    lp.integrality_ = [kinds[int(flag)] for flag in model.integer]
    return lp


# HiGHS's reported status when its reported objective is not the returned solution's
UNPROVEN = "unproven"

_STATUS = {
    "kOptimal": "optimal",
    "kTimeLimit": "time_limit",
    "kInfeasible": "infeasible",
    "kUnboundedOrInfeasible": "infeasible",
    "kInterrupt": "interrupted",
    "kSolutionLimit": "solution_limit",
    "kIterationLimit": "iteration_limit",
}


def solve_matrix_model(
    model: MatrixModel,
    settings: SolverSettings,
    start: np.ndarray | None = None,
    names: tuple[list[str], list[str]] | None = None,
    write_to: str | None = None,
) -> MilpOutcome:
    """Pass the model to HiGHS, optionally warm-started, and solve it.

    Parameters
    ----------
    model
        The MILP.
    settings
        Limits and switches.
    start
        A feasible column vector to start from (a seed configuration), or ``None``.
    names
        Column and row names, given to HiGHS so that a written model is readable.
    write_to
        Write the model to this file (``.mps`` or ``.lp``) before solving.

    Returns
    -------
    MilpOutcome
        Status, best solution, objective, bound and gap (never raises at a time limit).
    """
    begin = time.perf_counter()
    solver = new_highs(settings)
    lp = to_highs_lp(model)
    if names is not None:
        lp.col_names_, lp.row_names_ = names
    solver.passModel(lp)
    if write_to is not None:
        # HiGHS infers the format from the name, so the temporary file keeps the suffix
        atomic_write_with(
            write_to,
            lambda temporary: solver.writeModel(str(temporary)),
            option="write_model",
            suffix=Path(write_to).suffix,
        )
    accepted = None
    if start is not None:
        solution = highspy.HighsSolution()
        solution.col_value = list(map(float, start))
        solution.value_valid = True
        accepted = solver.setSolution(solution) == highspy.HighsStatus.kOk
    handoff = time.perf_counter() - begin

    begin = time.perf_counter()
    solver.run()
    elapsed = time.perf_counter() - begin
    raw_status = solver.getModelStatus().name
    status = _STATUS.get(raw_status, raw_status.removeprefix("k").lower())
    info = solver.getInfo()
    has_solution = info.primal_solution_status == 2  # kSolutionStatusFeasible
    values = np.array(solver.getSolution().col_value) if has_solution else None
    sign = -1.0 if model.sense == "max" else 1.0
    objective = sign * info.objective_function_value if has_solution else None
    dual_bound = info.mip_dual_bound
    bound = sign * dual_bound if np.isfinite(dual_bound) else None
    gap = float(info.mip_gap) if has_solution and np.isfinite(info.mip_gap) else None
    if has_solution:
        assert values is not None and objective is not None  # both read when has_solution
        status, objective, gap = _trusted(model, values, status, objective, bound, gap, sign)
    if status == "optimal" and has_solution:
        gap = gap if gap is not None else 0.0
    return MilpOutcome(
        status=status if has_solution or status != "time_limit" else "time_limit",
        values=values,
        objective=objective,
        bound=bound,
        gap=gap,
        handoff_seconds=handoff,
        solve_seconds=elapsed,
        nodes=int(info.mip_node_count),
        warm_start_accepted=accepted,
    )


def _trusted(
    model: MatrixModel,
    values: np.ndarray,
    status: str,
    objective: float,
    bound: float | None,
    gap: float | None,
    sign: float,
) -> tuple[str, float, float | None]:
    """Status, objective and gap that agree with the solution HiGHS returned.

    HiGHS can report an objective that is not its solution's (seen with a warm start that
    presolve reduces the problem around: "optimal", objective and bound 0, for a solution of
    cost 1; cf. ERGO-Code/HiGHS issue 2900). The objective is then recomputed from the
    solution, and an "optimal" whose bound no longer meets it becomes ``"unproven"``.
    """
    computed = sign * float(model.cost @ values)
    if abs(computed - objective) <= 1e-6 * (1.0 + abs(computed)):
        return status, objective, gap
    if bound is not None:
        gap = abs(computed - bound) / max(abs(computed), 1e-10)
    # with a bound the gap was computed just above
    if status == "optimal" and (bound is None or cast(float, gap) > 1e-6):
        status = UNPROVEN
    return status, computed, gap
