"""SkyHaul's two-step heuristic (Alg. 1): radial, then angular; and Air-Part (radial only).

``two-step`` runs the radial step (:mod:`.radial`) and contracts relays across sessions
(:mod:`.contraction`). ``air-part`` is the radial step alone, the paper's baseline. With a relay
budget both maximize ``lambda`` instead: a bisection on the target ``lambda`` keeps the
highest one whose configuration fits the budget.

Before any work the run's size is estimated (:func:`skyhaul_opt.workload.check_chain_method`:
relays from the chain bound, GS yaw candidates) and refused beyond its limits. With a
``time_limit`` the yaw search, the contraction loop and the bisection stop at the limit and
return the best verified configuration found so far, with ``statistics["stopped"] = "time
limit"`` (the limit is soft until a first configuration is verified: the yaw search goes on
until one is); ``progress`` receives a short line every few seconds.

References
----------
R. K. Sheshadri et al., "SkyHaul", Alg. 1 "Joint Deployment, Connectivity and Routing", and
section "Large Scale Simulations" (Air-Part).
"""

from __future__ import annotations

import time
from collections.abc import Callable

from skyhaul_opt.bounds import gs_capacity_bound
from skyhaul_opt.configuration.model import Configuration, SolverOutput
from skyhaul_opt.errors import NoSolutionError, TargetNotMetError
from skyhaul_opt.heuristics.best_lambda import highest_reachable
from skyhaul_opt.heuristics.clock import STOPPED, RunClock
from skyhaul_opt.heuristics.contraction import angular_step
from skyhaul_opt.heuristics.radial import radial_step
from skyhaul_opt.heuristics.working import Working
from skyhaul_opt.heuristics.zigzag import half_turn
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.workload import DEFAULT_LIMITS, WorkLimits, check_chain_method

BUDGET_TOLERANCE = 1e-3


def _two_step(
    instance: Instance,
    target: float,
    yaw_step_deg: float,
    contract: bool,
    refine: bool,
    enough: int | None = None,
    clock: RunClock | None = None,
    yaw_search: str = "cached",
) -> tuple[Configuration, dict] | None:
    """Radial then (unless it already uses at most ``enough`` relays) angular."""
    clock = clock or RunClock()
    begin = time.perf_counter()
    radial = radial_step(instance, target, yaw_step_deg, clock, search=yaw_search)
    if radial is None:
        return None
    statistics = {
        "radial_relays": radial.relays,
        "radial_seconds": time.perf_counter() - begin,
        "gs_yaw_candidates": radial.candidates,
        "balanced_sectors": radial.balanced,
    }
    if radial.stopped:
        statistics["stopped"] = radial.stopped
    configuration = radial.configuration
    if contract and (enough is None or radial.relays > enough) and not clock.expired():
        begin = time.perf_counter()
        count = instance.ground_station.count or 1
        working, stats = angular_step(
            Working(instance, configuration), target, radial.sector, count, refine, clock
        )
        configuration = working.configuration()
        statistics.update(
            angular_seconds=time.perf_counter() - begin,
            contractions=stats.contractions,
            pairs_tried=stats.pairs_tried,
            pairs_screened_out=stats.screened,
            candidates_tried=stats.candidates_tried,
            refined_contractions=stats.refined,
        )
    if clock.stopped:
        statistics["stopped"] = STOPPED
    return configuration, statistics


def _with_budget(
    instance: Instance, budget: int, run: Callable, clock: RunClock
) -> tuple[Configuration, dict]:
    """The highest target lambda whose configuration uses at most ``budget`` relays."""
    found = run(1.0)
    if found is not None and found[0].relay_count <= budget:
        return found[0], {**found[1], "budget_lambda": 1.0}

    def within_budget(level: float):
        found = run(level)
        return found if found is not None and found[0].relay_count <= budget else None

    best = highest_reachable(within_budget, 1.0, clock, BUDGET_TOLERANCE, "budget: lambda")
    if best is None:
        within = " within the time limit" if clock.stopped else ""
        raise NoSolutionError(
            f"{instance.source}: no configuration with at most {budget} relays carries"
            f" traffic{within}"
        )
    level, (configuration, statistics) = best
    statistics = {**statistics, "budget_lambda": level}
    if clock.stopped:
        statistics["stopped"] = STOPPED
    return configuration, statistics


def solve_two_step(
    instance: Instance,
    target_lambda: float = 1.0,
    budget: int | None = None,
    yaw_step_deg: float = 1.0,
    contract: bool = True,
    refine: bool = True,
    time_limit: float | None = None,
    progress: Callable[[str], None] | None = None,
    limits: WorkLimits = DEFAULT_LIMITS,
    yaw_search: str = "cached",
) -> SolverOutput:
    """Run SkyHaul's two-step heuristic (or, with ``contract=False``, Air-Part).

    Parameters
    ----------
    instance
        The instance.
    target_lambda
        The satisfaction every session must reach (minimum-relay objective).
    budget
        Maximize ``lambda`` with at most this many relays instead.
    yaw_step_deg
        Spacing of the uniform part of the GS yaw search.
    contract
        Run the angular step (``False`` gives Air-Part).
    refine
        Let the angular step also try the best point of a contraction region.
    time_limit
        Seconds; at the limit the best verified configuration so far is returned (``None``:
        no limit).
    progress
        Called with a short line every few seconds on long runs (``None``: silent).
    limits
        Work limits checked before any work.
    yaw_search
        ``"cached"`` or ``"exhaustive"`` (:func:`~skyhaul_opt.heuristics.radial.radial_step`;
        the same configuration, the second kept for the benchmark).

    Returns
    -------
    SolverOutput
        The configuration, its parameters and statistics.

    Raises
    ------
    TargetNotMetError
        When no GS yaw gives chains that reach the target: it carries the fewest-relay
        configuration at the highest target reached (:mod:`.best_lambda`).
    NoSolutionError
        When no GS yaw gives a configuration that the verifier accepts (in the time allowed).
    WorkLimitError
        When the run's estimated size exceeds ``limits``.
    """
    name = "two-step" if contract else "air-part"
    turn = half_turn(instance.relay_radios)
    # a budget run starts with target 1, its largest
    check_target = 1.0 if budget is not None else target_lambda
    check_chain_method(instance, name, check_target, yaw_step_deg, turn, limits)
    clock = RunClock(time_limit, progress)
    parameters = {
        "yaw_step_deg": yaw_step_deg,
        "contract": contract,
        "refine": refine,
        "budget": budget,
        "time_limit": time_limit,
    }

    def run(target: float):
        # with a budget, a radial configuration that already fits needs no contraction
        return _two_step(
            instance, target, yaw_step_deg, contract, refine, budget, clock, yaw_search
        )

    if budget is not None:
        configuration, statistics = _with_budget(instance, budget, run, clock)
        return SolverOutput(configuration, parameters, statistics)
    found = run(target_lambda)
    if found is not None:
        configuration, statistics = found
        return SolverOutput(configuration, parameters, statistics)
    within = f" within the time limit of {time_limit:g} s" if clock.stopped else ""
    message = (
        f"{instance.source}: {name}: no GS yaw gives chains that reach lambda"
        f" {target_lambda:g}{within}"
    )

    def reachable(level: float):
        return radial_step(instance, level, yaw_step_deg, clock, search=yaw_search, first=True)

    # no configuration exceeds the GS capacity bound: the bisection need not look above it
    high = min(target_lambda, gs_capacity_bound(instance).lam)
    below = highest_reachable(reachable, high, clock)
    found = None if below is None else run(below[0])
    if found is None:
        raise NoSolutionError(message)
    configuration, statistics = found
    assert below is not None  # found is None when below is
    statistics.update(target_met=False, reached_target=below[0])
    raise TargetNotMetError(message, SolverOutput(configuration, parameters, statistics))
