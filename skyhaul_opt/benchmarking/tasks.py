"""Running one method on one instance for a benchmark: always through the verifier."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from skyhaul_opt.configuration.model import Configuration
from skyhaul_opt.errors import (
    InfeasibleInstanceError,
    NoSolutionError,
    SkyhaulError,
    TargetNotMetError,
)
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.solve import solve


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
    """Solve with ``method`` through :func:`skyhaul_opt.solve.solve` (solver, then verifier).

    The verifier's figures are what is recorded: relays, ``lambda`` and the traffic
    satisfaction (net max-min fair throughput over net demand). A method that reaches a lower
    ``lambda`` than the target is recorded as ``"target not met"`` with the figures of its
    best verified configuration; one that finds nothing the verifier accepts is recorded with
    its status and no figures.
    """
    begin = time.perf_counter()
    status = "ok"
    try:
        solution, report = solve(instance, method, target, options)
    except TargetNotMetError as error:
        if error.solution is None:  # its best configuration was rejected
            return MethodRun(method, "no solution", time.perf_counter() - begin)
        solution, report, status = error.solution, error.report, "target not met"
    except SkyhaulError as error:
        if isinstance(error, InfeasibleInstanceError):
            status = "infeasible"  # proved before any solver ran
        elif isinstance(error, NoSolutionError):
            status = "no solution"  # the method found nothing the verifier accepts
        else:
            status = f"error ({type(error).__name__})"
        return MethodRun(method, status, time.perf_counter() - begin)
    return MethodRun(
        method,
        status,
        time.perf_counter() - begin,
        solution.configuration,
        solution.configuration.relay_count,
        float(report.lam),
        None if report.traffic_satisfaction is None else float(report.traffic_satisfaction),
        dict(solution.statistics),
    )
