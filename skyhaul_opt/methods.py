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

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from skyhaul_opt.configuration.model import SolverOutput
from skyhaul_opt.formulations.params import MilpParams, MilpSteinerParams
from skyhaul_opt.heuristics.params import (
    AirPartParams,
    LnsParams,
    MaxCapParams,
    MinDroneParams,
    SteinerMstParams,
    TwoStepAssignParams,
    TwoStepParams,
)
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.method_runs import (
    check_milp,
    check_steiner_mst,
    check_two_step,
    milp_seeds,
    needs_two_radio_relays,
    run_air_part,
    run_lns,
    run_maxcap,
    run_milp,
    run_milp_steiner,
    run_min_drone,
    run_steiner_mst,
    run_two_step,
    run_two_step_assign,
)
from skyhaul_opt.params import Params
from skyhaul_opt.statistics import (
    BaselineStatistics,
    MilpStatistics,
    RadialStatistics,
    SearchStatistics,
    Statistics,
)
from skyhaul_opt.workload import WorkLimits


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
    multi_gs
        Whether the method plans for several ground stations (the others refuse multi-GS
        instances before any work).
    multi_gs_variant
        Whether the method exists for several ground stations only (on one GS it repeats
        another method), so single-GS comparisons leave it out.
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
    multi_gs: bool = False
    multi_gs_variant: bool = False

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


METHODS: dict[str, Method] = {
    m.name: m
    for m in (
        Method(
            "two-step",
            "SkyHaul (the paper's Alg. 1): radial step, then angular contraction",
            run_two_step,
            TwoStepParams,
            RadialStatistics,
            check=check_two_step,
            multi_gs=True,
        ),
        Method(
            "air-part",
            "the radial step alone (the paper's Air-Part baseline)",
            run_air_part,
            AirPartParams,
            RadialStatistics,
            check=needs_two_radio_relays("air-part"),
        ),
        Method(
            "two-step-assign",
            "beyond the paper, several GSs: candidate GSs added greedily, each application to"
            " one GS, two-step per GS",
            run_two_step_assign,
            TwoStepAssignParams,
            check=needs_two_radio_relays("two-step-assign"),
            multi_gs=True,
            multi_gs_variant=True,
        ),
        Method(
            "maxcap",
            "one chain per session sized in isolation for full satisfaction (baseline)",
            run_maxcap,
            MaxCapParams,
            check=needs_two_radio_relays("maxcap"),
        ),
        Method(
            "lns",
            "beyond the paper: two-step and air-part improved by verified moves (hops sized"
            " to their radios, relay removal, merges); 25 s limit by default",
            run_lns,
            LnsParams,
            SearchStatistics,
            check=needs_two_radio_relays("lns"),
        ),
        Method(
            "steiner-mst",
            "minimum spanning tree with relays on long edges; ignores demands (baseline)",
            run_steiner_mst,
            SteinerMstParams,
            measures_lambda=True,
            check=check_steiner_mst,
        ),
        Method(
            "min-drone",
            "no relays; the GS yaw that maximizes lambda (the paper's field baseline)",
            run_min_drone,
            MinDroneParams,
            measures_lambda=True,
        ),
        Method(
            "milp",
            "exact DCR on a grid of sites and yaws (Pyomo/HiGHS); min relays, or max lambda"
            " with --budget",
            run_milp,
            MilpParams,
            MilpStatistics,
            prepare=milp_seeds,
            check=check_milp,
            exact=True,
            multi_gs=True,
        ),
        Method(
            "milp-steiner",
            "minimum Steiner points on the MILP grid, connectivity only (a bound)",
            run_milp_steiner,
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
