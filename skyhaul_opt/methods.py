"""The solvers that ``skyhaul solve --method`` can run.

Each method maps an :class:`~skyhaul_opt.instance.Instance`, the target ``lambda`` and its
options to a :class:`~skyhaul_opt.configuration.SolverOutput`. Methods that minimize relays
are verified at the target (default 1); methods with a fixed relay budget (which maximize
``lambda``) and demand-oblivious ones only need a valid, connected configuration (target 0)
unless a target is given.

Before any work, :func:`skyhaul_opt.solve.solve` runs each method's ``check``: it refuses, with
one line and exit 2, what the method cannot take. The chain methods (two-step, air-part,
maxcap, steiner-mst) need relays with at least 2 radios, two of them at least 60 degrees
apart: a relay links its upstream and downstream neighbours on two radios whose boresights the
zig-zag or straight chain aims at, while a one-radio relay would time-share one radio for both,
and radios closer together fold the chain back on itself (docs/design-notes.md). The MILP
computes any layout and takes one-radio relays; min-drone places no relay. Each method's work
is estimated and bounded by :mod:`skyhaul_opt.workload` before it builds anything.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from skyhaul_opt.configuration.model import SolverOutput
from skyhaul_opt.errors import InputError
from skyhaul_opt.heuristics.min_drone import solve_min_drone
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.workload import DEFAULT_LIMITS, WorkLimits, check_tree_method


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
        ``run(instance, target_lambda, **options) -> SolverOutput``.
    measures_lambda
        Whether the method never aims at a target ``lambda`` (a fixed relay budget, as for
        MinDrone, or no regard for demands, as for Steiner-MST): it is then verified at target
        0 unless a target is given. Methods that take ``budget`` as an option do so only
        when it is set.
    check
        ``check(instance, options, limits)``: raises :class:`~skyhaul_opt.errors.InputError`
        for an instance or option the method cannot take; cheap, run before any work.
    timed
        Whether ``run`` takes ``time_limit`` and ``progress``; a one-pass method (its size
        already bounded by its check) does not, and :func:`skyhaul_opt.solve.solve` drops them.
    bounded
        Whether ``run`` takes ``limits=`` (:class:`~skyhaul_opt.workload.WorkLimits`) and
        estimates its own work against them.
    """

    name: str
    summary: str
    run: Callable[..., SolverOutput]
    measures_lambda: bool = False
    check: Callable[[Instance, dict[str, Any], WorkLimits], None] | None = None
    bounded: bool = False
    timed: bool = True

    def maximizes_lambda(self, options: dict[str, Any]) -> bool:
        """Whether this run measures ``lambda`` instead of reaching a target with fewest relays."""
        return self.measures_lambda or options.get("budget") is not None

    def default_target(self, options: dict[str, Any]) -> float:
        """The target lambda the verifier checks when none is given."""
        return 0.0 if self.maximizes_lambda(options) else 1.0


# A chain turns by 180 deg minus the widest separation of two relay radios at every relay
# (heuristics/zigzag.py), so each hop advances cos((180 - separation) / 2) of its length along
# the way: half at a 60 deg separation. Below that, chains fold back on themselves: they
# need several times the relays (0.5 deg apart: 230 times) and the run takes many minutes to
# find that no yaw works.
MIN_CHAIN_SEPARATION_DEG = 60.0


def needs_two_radio_relays(name: str) -> Callable[[Instance, dict[str, Any], WorkLimits], None]:
    """The check of a chain method: relays with 2 radios at least 60 degrees apart."""

    def check(instance: Instance, options: dict[str, Any], limits: WorkLimits) -> None:
        from skyhaul_opt.heuristics.zigzag import best_separation

        layout = instance.relay_radios
        if layout.count is not None and layout.count < 2:
            raise InputError(
                instance.source,
                "relays.radios",
                f"{name} needs relays with at least 2 radios; use --method milp or min-drone",
            )
        separation = math.degrees(best_separation(layout)[0])
        if separation < MIN_CHAIN_SEPARATION_DEG - 1e-9:
            raise InputError(
                instance.source,
                "relays.offsets_deg",
                f"{name} needs two relay radios at least {MIN_CHAIN_SEPARATION_DEG:g} deg apart"
                f" (the widest pair here is {separation:.3g} deg); use --method milp",
            )

    return check


def _check_steiner_mst(instance: Instance, options: dict[str, Any], limits: WorkLimits) -> None:
    needs_two_radio_relays("steiner-mst")(instance, options, limits)
    max_hop = options.get("max_hop_m")
    if max_hop is not None:
        if isinstance(max_hop, bool) or not (
            isinstance(max_hop, int | float) and math.isfinite(max_hop) and max_hop > 0
        ):
            raise InputError(
                "<argument>", "--max-hop", f"must be a finite number > 0, got {max_hop}"
            )
    else:
        max_hop = float(instance.profile.max_range(instance.profile.threshold))
    check_tree_method(instance, "steiner-mst", max_hop, limits)


def _min_drone(instance: Instance, target_lambda: float) -> SolverOutput:
    return solve_min_drone(instance)


def _two_step(
    instance: Instance, target_lambda: float, limits: WorkLimits = DEFAULT_LIMITS, **options
) -> SolverOutput:
    from skyhaul_opt.heuristics.two_step import solve_two_step

    return solve_two_step(instance, target_lambda, limits=limits, **options)


def _air_part(
    instance: Instance, target_lambda: float, limits: WorkLimits = DEFAULT_LIMITS, **options
) -> SolverOutput:
    from skyhaul_opt.heuristics.two_step import solve_two_step

    return solve_two_step(instance, target_lambda, contract=False, limits=limits, **options)


def _maxcap(
    instance: Instance, target_lambda: float, limits: WorkLimits = DEFAULT_LIMITS, **options
) -> SolverOutput:
    from skyhaul_opt.heuristics.maxcap import solve_maxcap

    return solve_maxcap(instance, target_lambda, limits=limits, **options)


def _steiner_mst(
    instance: Instance, target_lambda: float, limits: WorkLimits = DEFAULT_LIMITS, **options
) -> SolverOutput:
    from skyhaul_opt.heuristics.steiner_mst import solve_steiner_mst

    return solve_steiner_mst(instance, **options)


def _lns(
    instance: Instance, target_lambda: float, limits: WorkLimits = DEFAULT_LIMITS, **options
) -> SolverOutput:
    from skyhaul_opt.formulations.milp_window import MilpWindows
    from skyhaul_opt.heuristics.lns.search import solve_lns

    windows = MilpWindows(limits=limits)
    return solve_lns(instance, target_lambda, limits=limits, large_moves=(windows,), **options)


def _milp(
    instance: Instance, target_lambda: float, limits: WorkLimits = DEFAULT_LIMITS, **options
) -> SolverOutput:
    from skyhaul_opt.formulations.milp import MilpOptions, solve_milp

    _solver_limits(options)
    return solve_milp(instance, target_lambda, MilpOptions(**options, limits=limits))


def _solver_limits(options: dict[str, Any]) -> None:
    """Fold the heuristics' ``time_limit`` and ``progress`` into the MILP's own options."""
    from skyhaul_opt.formulations.highs_backend import SolverSettings

    time_limit = options.pop("time_limit", None)
    progress = options.pop("progress", None)
    if time_limit is not None:
        settings = options.get("settings") or SolverSettings()
        options["settings"] = dataclasses.replace(settings, time_limit=time_limit)
    if progress is not None and options.get("report") is None:
        options["report"] = progress


def _milp_steiner(
    instance: Instance, target_lambda: float, limits: WorkLimits = DEFAULT_LIMITS, **options
) -> SolverOutput:
    from skyhaul_opt.formulations.steiner import solve_milp_steiner

    _solver_limits(options)
    return solve_milp_steiner(instance, options.get("grid"), options.get("settings"), limits=limits)


METHODS: dict[str, Method] = {
    m.name: m
    for m in (
        Method(
            "two-step",
            "SkyHaul (the paper's Alg. 1): radial step, then angular contraction",
            _two_step,
            check=needs_two_radio_relays("two-step"),
            bounded=True,
        ),
        Method(
            "air-part",
            "the radial step alone (the paper's Air-Part baseline)",
            _air_part,
            check=needs_two_radio_relays("air-part"),
            bounded=True,
        ),
        Method(
            "maxcap",
            "one chain per session sized in isolation for full satisfaction (baseline)",
            _maxcap,
            check=needs_two_radio_relays("maxcap"),
            bounded=True,
        ),
        Method(
            "lns",
            "beyond the paper: two-step and air-part improved by verified moves (hops sized"
            " to their radios, relay removal, merges); 25 s limit by default",
            _lns,
            check=needs_two_radio_relays("lns"),
            bounded=True,
        ),
        Method(
            "steiner-mst",
            "minimum spanning tree with relays on long edges; ignores demands (baseline)",
            _steiner_mst,
            measures_lambda=True,
            check=_check_steiner_mst,
            bounded=True,
            timed=False,
        ),
        Method(
            "min-drone",
            "no relays; the GS yaw that maximizes lambda (the paper's field baseline)",
            _min_drone,
            measures_lambda=True,
            timed=False,
        ),
        Method(
            "milp",
            "exact DCR on a grid of sites and yaws (Pyomo/HiGHS); min relays, or max lambda"
            " with --budget",
            _milp,
            bounded=True,
        ),
        Method(
            "milp-steiner",
            "minimum Steiner points on the MILP grid, connectivity only (a bound)",
            _milp_steiner,
            measures_lambda=True,
            bounded=True,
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
