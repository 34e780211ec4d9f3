"""``solve``: run a method and pass its configuration through the verifier before it is reported.

This is the only way the command line, the benchmarks and Python users obtain solutions: no
configuration leaves this module unverified. It returns a :class:`~skyhaul_opt.result.Result`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

from skyhaul_opt.bounds import gs_capacity_bound
from skyhaul_opt.configuration.model import Solution, SolverOutput
from skyhaul_opt.errors import (
    InfeasibleInstanceError,
    InputError,
    NoSolutionError,
    ProvenInfeasibleError,
    SkyhaulError,
    TargetNotMetError,
)
from skyhaul_opt.instance.feasibility import check_sessions_feasible
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.instance.single_gs import require_single_gs
from skyhaul_opt.logs import MILP, PROGRESS
from skyhaul_opt.method_runs import Hooks
from skyhaul_opt.methods import DEFAULT_METHOD, METHODS, Method, get_method
from skyhaul_opt.params import Params
from skyhaul_opt.result import Result, Status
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
    method: str = DEFAULT_METHOD,
    target_lambda: float | None = None,
    params: Params | None = None,
    *,
    limits: WorkLimits | None = None,
    progress: Callable[[str], None] | None = None,
    log: Callable[[str], None] | None = None,
    solver_log: bool = False,
    **keywords: Any,
) -> Result:
    """Solve an instance with a registered method and verify the result.

    Parameters
    ----------
    instance
        The instance (:func:`skyhaul_opt.read_instance`).
    method
        A registered method (:data:`skyhaul_opt.METHODS`): ``two-step`` (default), ``air-part``,
        ``maxcap``, ``lns``, ``steiner-mst``, ``min-drone``, ``milp``, ``milp-steiner``.
    target_lambda
        The satisfaction the configuration must reach, in [0, 1]; ``None`` takes the method's
        default (1 for minimum-relay methods, 0 for fixed-budget and demand-oblivious ones).
    params
        The method's parameters, an instance of its class (``METHODS[method].params``:
        :class:`~skyhaul_opt.heuristics.params.TwoStepParams`, ...); ``None``: the defaults.
    limits
        Work limits every run is checked against before it builds anything
        (:class:`~skyhaul_opt.workload.WorkLimits`); ``None``: the defaults.
    progress
        Called with a progress line every few seconds by the methods that search; ``None``:
        the ``skyhaul_opt.progress`` logger (:mod:`skyhaul_opt.logs`) at ``INFO``.
    log
        Called with the MILP's lines about its model; ``None``: the ``skyhaul_opt.milp``
        logger.
    solver_log
        Let the MILP solver print its own log.
    **keywords
        Parameters of the method by name (``time_limit=30``, ``ring_step_m=25``), set on top of
        ``params``; work limits by name (``max_grid_points=1e6``) too.

    Returns
    -------
    Result
        The verified configuration, the verifier's report, the status and the statistics.
        A run that does not meet the target returns a result too: ``status`` says why,
        ``message`` in one line, ``raise_for_status()`` raises the error.

    Raises
    ------
    InputError
        For a method, parameter or instance value the method cannot take (an unknown
        parameter name lists the accepted ones), or a run whose estimated size exceeds a work
        limit (:class:`~skyhaul_opt.workload.WorkLimitError`); all checked before any work.

    Examples
    --------
    >>> import skyhaul_opt as sk
    >>> inst = sk.read_instance("instances/paper/exp1-near.json")
    >>> res = sk.solve(inst, "two-step")
    >>> res.status, res.relays, round(res.lam, 4)
    (<Status.FEASIBLE: 'feasible'>, 1, 1.0)
    """
    if method not in METHODS:
        known = ", ".join(sorted(METHODS))
        raise InputError("<argument>", "method", f'unknown method "{method}" (known: {known})')
    entry = get_method(method)
    keywords = dict(keywords)
    limits = WorkLimits.pop_from(keywords) if limits is None else limits
    params = _params(entry, params, keywords)
    target = entry.default_target(params) if target_lambda is None else target_lambda
    if isinstance(target, bool) or not isinstance(target, int | float) or not 0.0 <= target <= 1.0:
        raise InputError("<argument>", "target_lambda", f"must lie in [0, 1], got {target}")
    hooks = Hooks(progress=progress or PROGRESS.info, log=log or MILP.info, solver_log=solver_log)
    try:
        if not entry.multi_gs:
            require_single_gs(instance, f'method "{method}"')
        if entry.check is not None:
            entry.check(instance, params, limits)
        check_sessions_feasible(instance)
        check_fleet(instance, target)
        if entry.prepare is not None:
            params = entry.prepare(instance, target, params, hooks, solve)
        solution, report = _verified_run(instance, entry, target, params, limits, hooks)
    except InputError:
        raise
    except TargetNotMetError as error:
        if error.solution is None:
            return _failed(instance, entry, params, target, Status.NO_SOLUTION, error)
        return _failed(instance, entry, params, target, Status.TARGET_NOT_MET, error)
    except (InfeasibleInstanceError, ProvenInfeasibleError) as error:
        return _failed(instance, entry, params, target, Status.INFEASIBLE, error)
    except NoSolutionError as error:
        return _failed(instance, entry, params, target, Status.NO_SOLUTION, error)
    return Result(
        instance=instance,
        method=method,
        params=params,
        status=_status(solution.statistics),
        target_lambda=target,
        statistics=entry.statistics.from_record(solution.statistics),
        report=report,
        solution=solution,
    )


def methods_reference() -> str:
    """The methods and their parameters, as ``help(skyhaul_opt.solve)`` shows them."""
    from skyhaul_opt.params import flat_fields, spec_of

    lines = ["", "    Methods and their parameters", "    ----------------------------"]
    for entry in METHODS.values():
        lines += ["", f"    {entry.name} ({entry.params.__name__})", f"        {entry.summary}"]
        for path, item in flat_fields(entry.params):
            spec = spec_of(item)
            default = item.default_factory() if callable(item.default_factory) else item.default
            unit = f" [{spec.unit}]" if spec.unit else ""
            name = ".".join(path)
            shown = "()" if spec.repeated else repr(default)
            lines.append(f"        {name}{unit} = {shown}: {spec.help}")
    return "\n".join(lines) + "\n"


def _params(entry: Method, params: Params | None, keywords: dict[str, Any]) -> Params:
    """The method's parameters: ``params`` (or the defaults) with ``keywords`` set."""
    if params is not None and not isinstance(params, entry.params):
        raise InputError(
            "<argument>",
            "params",
            f"{entry.name} takes {entry.params.__name__}, got {type(params).__name__}",
        )
    return entry.params.from_keywords(keywords, params)


def _status(statistics: dict[str, Any]) -> Status:
    """A verified run's status: the MILP's proof or time limit, else feasible."""
    if statistics.get("proven_optimal") or statistics.get("status") == "optimal":
        return Status.OPTIMAL
    if statistics.get("status") == "time_limit":
        return Status.TIME_LIMIT
    return Status.FEASIBLE


def _failed(instance, entry, params, target, status: Status, error: SkyhaulError) -> Result:
    """The result of a run that does not meet the target (with its best configuration, if any)."""
    solution = getattr(error, "solution", None)
    record = {} if solution is None else solution.statistics
    return Result(
        instance=instance,
        method=entry.name,
        params=params,
        status=status,
        target_lambda=target,
        statistics=entry.statistics.from_record(record),
        report=getattr(error, "report", None),
        message=str(error),
        solution=solution,
        error=error,
    )


def _verified_run(
    instance: Instance,
    entry: Method,
    target: float,
    params: Params,
    limits: WorkLimits,
    hooks: Hooks,
) -> tuple[Solution, VerificationReport]:
    """Run the method and verify its configuration (below the target: its best one)."""
    start = time.perf_counter()
    try:
        output = entry.run(instance, target, params, limits, hooks)
    except TargetNotMetError as error:
        elapsed = time.perf_counter() - start
        raise _verified_best(instance, entry.name, target, error, elapsed) from None
    elapsed = time.perf_counter() - start
    report = verify(instance, output.configuration, target=target)
    if not report.feasible:
        reasons = "; ".join(report.reasons)
        note = output.statistics.get("note")
        note = f"{note}, but " if note else ""
        raise NoSolutionError(
            f"{instance.source}: {entry.name}: {note}the verifier rejects the configuration:"
            f" {reasons}"
        )
    statistics = {"solve_seconds": elapsed, **output.statistics}
    return _solution(instance, entry.name, target, output, report, statistics), report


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


solve.__doc__ = (solve.__doc__ or "") + methods_reference()
