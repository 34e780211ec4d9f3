"""Running one method on one instance for a benchmark: always through the verifier."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from skyhaul_opt.configuration.model import Configuration
from skyhaul_opt.errors import InfeasibleInstanceError, SkyhaulError
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.result import Result, Status
from skyhaul_opt.solving import solve


@dataclass
class MethodRun:
    """One method's verified result on one instance (``configuration`` is None on failure)."""

    method: str
    status: str
    seconds: float
    configuration: Configuration | None = None
    relays: int | None = None
    lam: float | None = None
    satisfaction: float | None = None
    statistics: dict[str, Any] | None = None


def run_method(
    instance: Instance,
    method: str,
    target: float | None = None,
    options: dict[str, Any] | None = None,
) -> MethodRun:
    """Solve with ``method`` through :func:`skyhaul_opt.solve` (solver, then verifier).

    ``options`` are the method's parameters by name. The verifier's figures are what is
    recorded: relays, ``lambda`` and the traffic satisfaction (net max-min fair throughput
    over net demand). A method that reaches a lower ``lambda`` than the target is recorded as
    ``"target not met"`` with the figures of its best verified configuration; one that finds
    nothing the verifier accepts is recorded with its status and no figures.
    """
    begin = time.perf_counter()
    try:
        result = solve(instance, method, target, **(options or {}))
    except SkyhaulError as error:  # refused before any work (a work limit, a radio layout)
        return MethodRun(method, f"error ({type(error).__name__})", time.perf_counter() - begin)
    seconds = time.perf_counter() - begin
    status = row_status(result)
    if result.solution is None or result.report is None:
        return MethodRun(method, status, seconds)
    report = result.report
    return MethodRun(
        method,
        status,
        seconds,
        result.solution.configuration,
        result.solution.configuration.relay_count,
        float(report.lam),
        None if report.traffic_satisfaction is None else float(report.traffic_satisfaction),
        dict(result.solution.statistics),
    )


def row_status(result: Result) -> str:
    """How a benchmark row names the way a run ended (the words of the committed CSVs)."""
    if isinstance(result.error, InfeasibleInstanceError):
        return "infeasible"  # proved before any solver ran
    if result.status is Status.TARGET_NOT_MET:
        return "target not met"
    return "ok" if result.feasible else "no solution"  # nothing the verifier accepts
