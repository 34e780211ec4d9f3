"""How each method runs: the check of what it takes, and its adapter to the solver.

An adapter maps an instance, the target ``lambda``, the method's typed parameters, the work
limits and the :class:`Hooks` to the solver's own call (heavy solver modules are imported on
first use, so that the command line starts fast). The registry that names them is
:mod:`skyhaul_opt.methods`.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from skyhaul_opt.configuration.model import SolverOutput
from skyhaul_opt.errors import InputError, SkyhaulError, TargetNotMetError
from skyhaul_opt.heuristics.min_drone import solve_min_drone
from skyhaul_opt.heuristics.params import (
    SteinerMstParams,
)
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.workload import WorkLimits, check_tree_method

Progress = Callable[[str], None] | None


@dataclass(frozen=True)
class Hooks:
    """Where a run's lines go (all ``None``: silent).

    Attributes
    ----------
    progress
        A searching method's progress line every few seconds.
    log
        The MILP's lines about its model (size, reductions).
    solver_log
        Whether the MILP solver prints its own log (on standard output).
    """

    progress: Progress = None
    log: Progress = None
    solver_log: bool = False


# A chain turns by 180 deg minus the widest separation of two relay radios at every relay
# (heuristics/zigzag.py), so each hop advances cos((180 - separation) / 2) of its length along
# the way: half at a 60 deg separation. Below that, chains fold back on themselves: they
# need several times the relays (0.5 deg apart: 230 times) and the run takes many minutes to
# find that no yaw works.
MIN_CHAIN_SEPARATION_DEG = 60.0


def needs_two_radio_relays(name: str) -> Callable[[Instance, Any, WorkLimits], None]:
    """The check of a chain method: relays with 2 radios at least 60 degrees apart."""

    def check(instance: Instance, params: Any, limits: WorkLimits) -> None:
        from skyhaul_opt.heuristics.zigzag import best_separation

        layout = instance.relay_radios
        if layout.count is not None and layout.count < 2:
            raise InputError(
                instance.source,
                "relays.radios",
                f"{name} needs relays with at least 2 radios; use method='milp' or"
                " method='min-drone'",
            )
        separation = math.degrees(best_separation(layout)[0])
        if separation < MIN_CHAIN_SEPARATION_DEG - 1e-9:
            raise InputError(
                instance.source,
                "relays.offsets_deg",
                f"{name} needs two relay radios at least {MIN_CHAIN_SEPARATION_DEG:g} deg apart"
                f" (the widest pair here is {separation:.3g} deg); use method='milp'",
            )

    return check


def check_two_step(instance: Instance, params: Any, limits: WorkLimits) -> None:
    """Two-step's check: two-radio relays; on several GSs, no budget (the paper's greedy)."""
    needs_two_radio_relays("two-step")(instance, params, limits)
    if instance.multi_gs and params.budget is not None:
        raise InputError(
            instance.source,
            "ground_stations",
            "two-step on several ground stations (the paper's greedy) minimizes relays only;"
            " use method='milp' for a relay budget",
        )


def check_steiner_mst(instance: Instance, params: SteinerMstParams, limits: WorkLimits) -> None:
    """Steiner-MST's check: two-radio relays and a positive maximum hop."""
    needs_two_radio_relays("steiner-mst")(instance, params, limits)
    max_hop = params.max_hop_m
    if max_hop is None:
        max_hop = float(instance.profile.max_range(instance.profile.threshold))
    check_tree_method(instance, "steiner-mst", max_hop, limits)


def check_milp(instance: Instance, params: Any, limits: WorkLimits) -> None:
    """The MILP's check: a multi-GS instance needs the matrix build (before any seed runs)."""
    from skyhaul_opt.formulations.milp import check_build

    check_build(instance, "pyomo" if params.solver != "highs" else params.build)


def run_min_drone(instance: Instance, target_lambda: float, params, limits, hooks) -> SolverOutput:
    """MinDrone: no relays, the GS yaw that maximizes lambda."""
    return solve_min_drone(instance)


def _init_deploy(params) -> contextlib.AbstractContextManager:
    """The context that runs Init_Deploy with the solver ``params.init_deploy`` names."""
    if params.init_deploy == "multiplier":
        return contextlib.nullcontext()
    from skyhaul_opt.formulations.init_deploy_cvx import relax_cvx
    from skyhaul_opt.heuristics.init_deploy import relaxation_solver

    return relaxation_solver(relax_cvx)


def _with_init_deploy(run: Callable[[], SolverOutput], params) -> SolverOutput:
    """``run()`` under ``params.init_deploy``; a non-default solver is recorded in the output.

    The default is not recorded, so that solution files are those of before the choice.
    """

    def recorded(output: SolverOutput) -> SolverOutput:
        if params.init_deploy == "multiplier" or output is None:
            return output
        return replace(output, parameters={**output.parameters, "init_deploy": params.init_deploy})

    try:
        with _init_deploy(params):
            return recorded(run())
    except TargetNotMetError as error:
        error.output = recorded(error.output)
        raise


def _radial(instance: Instance, target_lambda: float, params, limits, hooks, **extra):
    """Two-step or Air-Part (``extra``: ``refine`` or ``contract=False``)."""
    from skyhaul_opt.heuristics.two_step import solve_two_step

    return _with_init_deploy(
        lambda: solve_two_step(
            instance,
            target_lambda,
            budget=params.budget,
            yaw_step_deg=params.yaw_step_deg,
            time_limit=params.time_limit,
            progress=hooks.progress,
            limits=limits,
            **extra,
        ),
        params,
    )


def _multi_gs(
    solver: Callable[..., SolverOutput], instance, target_lambda, params, limits, hooks, **extra
) -> SolverOutput:
    """A multi-GS chain method: the two-step parameters they share, and ``extra``."""
    return _with_init_deploy(
        lambda: solver(
            instance,
            target_lambda,
            yaw_step_deg=params.yaw_step_deg,
            refine=params.refine,
            time_limit=params.time_limit,
            progress=hooks.progress,
            limits=limits,
            **extra,
        ),
        params,
    )


def run_two_step(instance: Instance, target_lambda: float, params, limits, hooks) -> SolverOutput:
    """Two-step: the radial step, then the angular contraction (several GSs: the paper's greedy)."""
    if not instance.multi_gs:
        return _radial(instance, target_lambda, params, limits, hooks, refine=params.refine)
    from skyhaul_opt.heuristics.multi_gs.paper_greedy import solve_paper_greedy

    run = (solve_paper_greedy, instance, target_lambda, params, limits, hooks)
    return _multi_gs(*run, stop=params.gs_stop)


def run_two_step_assign(
    instance: Instance, target_lambda: float, params, limits, hooks
) -> SolverOutput:
    """Two-step-assign: GS sites chosen greedily, each application to one, two-step per GS."""
    from skyhaul_opt.heuristics.multi_gs.greedy import solve_two_step_assign

    run = (solve_two_step_assign, instance, target_lambda, params, limits, hooks)
    return _multi_gs(*run, gs_cost=params.gs_cost)


def run_air_part(instance: Instance, target_lambda: float, params, limits, hooks) -> SolverOutput:
    """Air-Part: the radial step alone."""
    return _radial(instance, target_lambda, params, limits, hooks, contract=False)


def run_maxcap(instance: Instance, target_lambda: float, params, limits, hooks) -> SolverOutput:
    """MaxCap: one chain per session sized in isolation."""
    from skyhaul_opt.heuristics.maxcap import solve_maxcap

    return _with_init_deploy(
        lambda: solve_maxcap(
            instance,
            target_lambda,
            yaw_step_deg=params.yaw_step_deg,
            time_limit=params.time_limit,
            progress=hooks.progress,
            limits=limits,
        ),
        params,
    )


def run_steiner_mst(
    instance: Instance, target_lambda: float, params, limits, hooks
) -> SolverOutput:
    """Steiner-MST: a spanning tree with relays on its long edges."""
    from skyhaul_opt.heuristics.steiner_mst import solve_steiner_mst

    return solve_steiner_mst(instance, max_hop_m=params.max_hop_m)


def run_lns(instance: Instance, target_lambda: float, params, limits, hooks) -> SolverOutput:
    """lns: two-step's and Air-Part's configurations improved by verified moves."""
    from skyhaul_opt.formulations.milp_window import MilpWindows
    from skyhaul_opt.heuristics.lns.search import solve_lns

    windows = MilpWindows(limits=limits)
    return solve_lns(
        instance,
        target_lambda,
        time_limit=params.time_limit,
        progress=hooks.progress,
        limits=limits,
        large_moves=(windows,),
    )


def _settings(params, hooks: Hooks):
    from skyhaul_opt.mip.highs import SolverSettings

    return SolverSettings(params.time_limit, params.mip_gap, params.threads, log=hooks.solver_log)


def run_milp(instance: Instance, target_lambda: float, params, limits, hooks) -> SolverOutput:
    """The DCR MILP on its grid (seeded by :func:`milp_seeds` when asked)."""
    from skyhaul_opt.formulations.milp import MilpOptions, solve_milp

    options = MilpOptions(
        grid=params.grid,
        budget=params.budget,
        splittable=params.splittable,
        build=params.build,
        solver=params.solver,
        settings=_settings(params, hooks),
        seeds=params.seeds,
        write_model=params.write_model,
        relay_limit=params.relay_limit,
        lower_bounds=params.lower_bounds,
        gs_cost=params.gs_cost,
        report=hooks.log,
        limits=limits,
    )
    return solve_milp(instance, target_lambda, options)


def milp_seeds(instance: Instance, target_lambda: float, params, hooks: Hooks, solve):
    """The MILP's parameters with MinDrone's and two-step's configurations added as seeds.

    On a multi-GS instance the seed is two-step-assign's (minimum relays only; MinDrone plans
    for one GS, and two-step's equal split is split, which the non-splittable MILP cannot use).

    Both run through ``solve`` (:func:`skyhaul_opt.solving.solve`), so that they are checked (a
    one-radio relay instance gets no two-step seed instead of a crash), bounded by the work
    limits and verified; a seed the verifier rejects is simply no seed. With a relay budget
    the two-step seed is two-step's own budget solution (the most ``lambda`` it reaches with
    at most ``budget`` relays), so that the MILP starts from what the heuristic achieves under
    the same variant. The MILP's ``time_limit`` bounds this heuristic run too.
    """
    if not params.auto_seed:
        return params
    seeds = []
    progress = hooks.progress
    seed_progress = None if progress is None else (lambda line: progress(f"seed: {line}"))
    runs: tuple[tuple[str, float | None, dict[str, Any]], ...] = (
        ("min-drone", 0.0, {}),
        (
            "two-step",
            None if params.budget is not None else target_lambda,
            {"budget": params.budget, "time_limit": params.time_limit, "progress": seed_progress},
        ),
    )
    if instance.multi_gs:  # two-step-assign has no budget variant: no seed then
        assign = {
            "gs_cost": params.gs_cost,
            "time_limit": params.time_limit,
            "progress": seed_progress,
        }
        runs = () if params.budget is not None else (("two-step-assign", target_lambda, assign),)
    for method, target, keywords in runs:
        # a method refusing the instance (a work limit, one-radio relays) gives no seed
        with contextlib.suppress(SkyhaulError):
            result = solve(instance, method, target, **keywords)
            if result.feasible:
                seeds.append(result.configuration)
    return replace(params, seeds=params.seeds + tuple(seeds))


def run_milp_steiner(
    instance: Instance, target_lambda: float, params, limits, hooks
) -> SolverOutput:
    """The grid Steiner bound."""
    from skyhaul_opt.formulations.steiner import solve_milp_steiner

    return solve_milp_steiner(instance, params.grid, _settings(params, hooks), limits=limits)
