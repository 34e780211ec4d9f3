"""Run a solver and pass its configuration through the verifier before anything is reported.

This is the only way the command line (and the benchmarks) obtain solutions: no
configuration leaves this module unverified.
"""

from __future__ import annotations

import math
import time
from typing import Any

from skyhaul_opt.bounds import gs_capacity_bound
from skyhaul_opt.configuration.model import Solution, SolverOutput
from skyhaul_opt.errors import InputError, NoSolutionError, TargetNotMetError
from skyhaul_opt.instance.feasibility import check_sessions_feasible
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.methods import METHODS, get_method
from skyhaul_opt.verifier import VerificationReport, verify
from skyhaul_opt.workload import WorkLimits, check_fleet


def json_safe(value: Any) -> Any:
    """Replace non-finite floats by ``None`` so that a document is valid JSON."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    return value


def _verified_best(
    instance: Instance, method: str, target: float, error: TargetNotMetError, elapsed: float
) -> NoSolutionError:
    """The solver's best configuration below the target, verified, in a one-line error.

    The message names the target, the best verified ``lambda`` and its relays, and the GS
    capacity bound (:func:`skyhaul_opt.bounds.gs_capacity_bound`), which tells "proven
    unreachable" from "not found". A configuration the verifier rejects is no result.
    """
    output = error.output
    # the file records the level the configuration was built for, so that it verifies as
    # written; the requested target stays in its statistics
    reached = float(output.statistics.get("reached_target", 0.0))
    report = verify(instance, output.configuration, target=reached)
    if not report.feasible:
        reasons = "; ".join(report.reasons)
        return NoSolutionError(f"{error}; its best configuration is rejected: {reasons}")
    bound = gs_capacity_bound(instance)
    verdict = "proven unreachable" if bound.proves_unreachable(target) else "not proven unreachable"
    statistics = {
        "solve_seconds": elapsed,
        **output.statistics,
        "gs_capacity_bound": bound.lam,
        "gs_capacity_limit": bound.limit,
        "requested_target_lambda": target,
    }
    solution = _solution(instance, method, reached, output, report, statistics)
    best = TargetNotMetError(
        f"{error}; best verified: lambda {report.lam:.4f} with"
        f" {output.configuration.relay_count} relays; {bound.describe()}: {verdict}",
        output,
    )
    best.solution, best.report = solution, report
    return best


def solve(
    instance: Instance,
    method: str,
    target_lambda: float | None = None,
    options: dict[str, Any] | None = None,
) -> tuple[Solution, VerificationReport]:
    """Solve an instance with a registered method and verify the result.

    Parameters
    ----------
    instance
        The instance.
    method
        A name from :data:`skyhaul_opt.methods.METHODS`.
    target_lambda
        The satisfaction the configuration must reach; ``None`` takes the method's default
        (1 for minimum-relay methods, 0 for fixed-budget ones).
    options
        Method options, passed to the solver as keyword arguments. The work limits of
        :class:`~skyhaul_opt.workload.WorkLimits` (``max_estimated_relays``,
        ``max_yaw_candidates``, ``max_grid_points``, ``max_table_mib``) may be given here too;
        the heuristics also take ``time_limit`` (seconds) and ``progress`` (a callable).

    Returns
    -------
    solution : Solution
        The verified solution, with metrics from the verifier and the solver's statistics.
    report : VerificationReport
        The verifier's full report.

    Raises
    ------
    InputError
        For a method, option or instance value the method cannot take, or a run whose
        estimated size exceeds a work limit (:class:`~skyhaul_opt.workload.WorkLimitError`);
        all checked before any work.
    InfeasibleInstanceError
        When a session is infeasible whatever the configuration, or the chain bound exceeds
        ``relays.max_fleet`` (checked before solving).
    TargetNotMetError
        When the method reaches a lower ``lambda`` than the target: the error carries the
        verified best configuration (``solution``, ``report``); exit code 3.
    NoSolutionError
        When the verifier rejects what the solver returned.
    """
    if method not in METHODS:
        known = ", ".join(sorted(METHODS))
        raise InputError("<argument>", "--method", f'unknown method "{method}" (known: {known})')
    entry = get_method(method)
    options = dict(options or {})
    limits = WorkLimits.pop_from(options)
    target = entry.default_target(options) if target_lambda is None else target_lambda
    if not 0.0 <= target <= 1.0:
        raise InputError("<argument>", "--target-lambda", f"must lie in [0, 1], got {target}")
    if entry.check is not None:
        entry.check(instance, options, limits)
    check_sessions_feasible(instance)
    check_fleet(instance, target)
    start = time.perf_counter()
    if entry.bounded:
        options["limits"] = limits
    if not entry.timed:  # one bounded pass: nothing to stop or report
        options.pop("time_limit", None)
        options.pop("progress", None)
    try:
        output = entry.run(instance, target, **options)
    except TargetNotMetError as error:
        raise _verified_best(instance, method, target, error, time.perf_counter() - start) from None
    elapsed = time.perf_counter() - start
    report = verify(instance, output.configuration, target=target)
    if not report.feasible:
        reasons = "; ".join(report.reasons)
        note = output.statistics.get("note")
        note = f"{note}, but " if note else ""
        raise NoSolutionError(
            f"{instance.source}: {method}: {note}the verifier rejects the configuration: {reasons}"
        )
    statistics = {"solve_seconds": elapsed, **output.statistics}
    return _solution(instance, method, target, output, report, statistics), report


def _solution(
    instance: Instance,
    method: str,
    target: float,
    output: SolverOutput,
    report: VerificationReport,
    statistics: dict[str, Any],
) -> Solution:
    """The solution record of a verified configuration."""
    return Solution(
        instance=instance.name,
        configuration=output.configuration,
        method=method,
        target_lambda=target,
        parameters=json_safe(output.parameters),
        metrics=json_safe(report.metrics()),
        statistics=json_safe(statistics),
    )
