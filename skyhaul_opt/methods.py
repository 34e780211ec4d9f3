"""The solvers that ``skyhaul solve --method`` can run.

Each method maps an :class:`~skyhaul_opt.instance.Instance`, the target ``lambda`` and its
options to a :class:`~skyhaul_opt.configuration.SolverOutput`. Methods that minimize relays
are verified at the target (default 1); methods with a fixed relay budget (which maximize
``lambda``) and demand-oblivious ones only need a valid, connected configuration (target 0)
unless a target is given.

Before any work, :func:`skyhaul_opt.solve` runs each method's ``check``: it refuses, with
one line and exit 2, what the method cannot take. The chain methods (two-step, air-part,
maxcap, steiner-mst) need relays with at least 2 radios, two of them at least 60 degrees
apart: a relay links its upstream and downstream neighbours on two radios whose boresights the
zig-zag or straight chain aims at, while a one-radio relay would time-share one radio for both,
and radios closer together fold the chain back on itself (docs/design-notes.md). The MILP
computes any layout and takes one-radio relays; min-drone places no relay. Each method's work
is estimated and bounded by :mod:`skyhaul_opt.workload` before it builds anything.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from skyhaul_opt.configuration.model import SolverOutput
from skyhaul_opt.errors import InputError, SkyhaulError, TargetNotMetError
from skyhaul_opt.formulations.params import MilpParams, MilpSteinerParams
from skyhaul_opt.heuristics.min_drone import solve_min_drone
from skyhaul_opt.heuristics.params import (
    AirPartParams,
    LnsParams,
    MaxCapParams,
    MinDroneParams,
    SteinerMstParams,
    TwoStepParams,
)
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.params import Params
from skyhaul_opt.statistics import (
    BaselineStatistics,
    MilpStatistics,
    RadialStatistics,
    SearchStatistics,
    Statistics,
)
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


@dataclass(frozen=True)
class Method:
    """A registered solver.

    Parameters
    ----------
    name
        The ``--method`` name.
    summary
        One line for ``--help``.
    run
        ``run(instance, target_lambda, params, limits, hooks) -> SolverOutput``.
    params
        The method's parameter class (:class:`~skyhaul_opt.params.Params`): its defaults,
        units, ranges and command-line flags.
    statistics
        The typed view of the method's statistics (:mod:`skyhaul_opt.statistics`).
    measures_lambda
        Whether the method never aims at a target ``lambda`` (a fixed relay budget, as for
        MinDrone, or no regard for demands, as for Steiner-MST): it is then verified at target
        0 unless a target is given. Methods with a ``budget`` parameter do so only when it is
        set.
    check
        ``check(instance, params, limits)``: raises :class:`~skyhaul_opt.errors.InputError`
        for an instance or parameter the method cannot take; cheap, run before any work.
    prepare
        ``prepare(instance, target_lambda, params, hooks, solve) -> params``, run after the
        checks and before the method: the MILP adds the built-in heuristics' configurations
        as seeds, each obtained through ``solve`` (so verified).
    exact
        Whether the method solves a program on a grid (the MILP and its Steiner bound)
        rather than being a heuristic or a baseline.
    """

    name: str
    summary: str
    run: Callable[..., SolverOutput]
    params: type[Params]
    statistics: type[Statistics] = BaselineStatistics
    measures_lambda: bool = False
    check: Callable[[Instance, Any, WorkLimits], None] | None = None
    prepare: Callable[..., Any] | None = None
    exact: bool = False

    def maximizes_lambda(self, params: Params) -> bool:
        """Whether this run measures ``lambda`` instead of reaching a target with fewest relays."""
        return self.measures_lambda or getattr(params, "budget", None) is not None

    def default_target(self, params: Params) -> float:
        """The target lambda the verifier checks when none is given."""
        return 0.0 if self.maximizes_lambda(params) else 1.0

    @property
    def timed(self) -> bool:
        """Whether the method searches under a time limit (it has a ``time_limit``)."""
        return "time_limit" in self.params.names()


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


def _check_steiner_mst(instance: Instance, params: SteinerMstParams, limits: WorkLimits) -> None:
    needs_two_radio_relays("steiner-mst")(instance, params, limits)
    max_hop = params.max_hop_m
    if max_hop is None:
        max_hop = float(instance.profile.max_range(instance.profile.threshold))
    check_tree_method(instance, "steiner-mst", max_hop, limits)


def _min_drone(instance: Instance, target_lambda: float, params, limits, hooks) -> SolverOutput:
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


def _two_step(instance: Instance, target_lambda: float, params, limits, hooks) -> SolverOutput:
    return _radial(instance, target_lambda, params, limits, hooks, refine=params.refine)


def _air_part(instance: Instance, target_lambda: float, params, limits, hooks) -> SolverOutput:
    return _radial(instance, target_lambda, params, limits, hooks, contract=False)


def _maxcap(instance: Instance, target_lambda: float, params, limits, hooks) -> SolverOutput:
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


def _steiner_mst(instance: Instance, target_lambda: float, params, limits, hooks) -> SolverOutput:
    from skyhaul_opt.heuristics.steiner_mst import solve_steiner_mst

    return solve_steiner_mst(instance, max_hop_m=params.max_hop_m)


def _lns(instance: Instance, target_lambda: float, params, limits, hooks) -> SolverOutput:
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


def _milp(instance: Instance, target_lambda: float, params, limits, hooks) -> SolverOutput:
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
        report=hooks.log,
        limits=limits,
    )
    return solve_milp(instance, target_lambda, options)


def _milp_seeds(instance: Instance, target_lambda: float, params, hooks: Hooks, solve):
    """The MILP's parameters with MinDrone's and two-step's configurations added as seeds.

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
    runs: tuple[tuple[str, float | None, dict[str, Any]], ...] = (
        ("min-drone", 0.0, {}),
        (
            "two-step",
            None if params.budget is not None else target_lambda,
            {
                "budget": params.budget,
                "time_limit": params.time_limit,
                "progress": None if progress is None else (lambda line: progress(f"seed: {line}")),
            },
        ),
    )
    for method, target, keywords in runs:
        # a method refusing the instance (a work limit, one-radio relays) gives no seed
        with contextlib.suppress(SkyhaulError):
            result = solve(instance, method, target, **keywords)
            if result.feasible:
                seeds.append(result.configuration)
    return replace(params, seeds=params.seeds + tuple(seeds))


def _milp_steiner(instance: Instance, target_lambda: float, params, limits, hooks) -> SolverOutput:
    from skyhaul_opt.formulations.steiner import solve_milp_steiner

    return solve_milp_steiner(instance, params.grid, _settings(params, hooks), limits=limits)


METHODS: dict[str, Method] = {
    m.name: m
    for m in (
        Method(
            "two-step",
            "SkyHaul (the paper's Alg. 1): radial step, then angular contraction",
            _two_step,
            TwoStepParams,
            RadialStatistics,
            check=needs_two_radio_relays("two-step"),
        ),
        Method(
            "air-part",
            "the radial step alone (the paper's Air-Part baseline)",
            _air_part,
            AirPartParams,
            RadialStatistics,
            check=needs_two_radio_relays("air-part"),
        ),
        Method(
            "maxcap",
            "one chain per session sized in isolation for full satisfaction (baseline)",
            _maxcap,
            MaxCapParams,
            check=needs_two_radio_relays("maxcap"),
        ),
        Method(
            "lns",
            "beyond the paper: two-step and air-part improved by verified moves (hops sized"
            " to their radios, relay removal, merges); 25 s limit by default",
            _lns,
            LnsParams,
            SearchStatistics,
            check=needs_two_radio_relays("lns"),
        ),
        Method(
            "steiner-mst",
            "minimum spanning tree with relays on long edges; ignores demands (baseline)",
            _steiner_mst,
            SteinerMstParams,
            measures_lambda=True,
            check=_check_steiner_mst,
        ),
        Method(
            "min-drone",
            "no relays; the GS yaw that maximizes lambda (the paper's field baseline)",
            _min_drone,
            MinDroneParams,
            measures_lambda=True,
        ),
        Method(
            "milp",
            "exact DCR on a grid of sites and yaws (Pyomo/HiGHS); min relays, or max lambda"
            " with --budget",
            _milp,
            MilpParams,
            MilpStatistics,
            prepare=_milp_seeds,
            exact=True,
        ),
        Method(
            "milp-steiner",
            "minimum Steiner points on the MILP grid, connectivity only (a bound)",
            _milp_steiner,
            MilpSteinerParams,
            MilpStatistics,
            measures_lambda=True,
            exact=True,
        ),
    )
}

DEFAULT_METHOD = "two-step"


def get_method(name: str) -> Method:
    """The registered method called ``name``.

    Raises
    ------
    KeyError
        When no method has that name.
    """
    return METHODS[name]
