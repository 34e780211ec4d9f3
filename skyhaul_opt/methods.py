"""The solvers that ``skyhaul solve --method`` can run.

Each method maps an :class:`~skyhaul_opt.instance.Instance`, the target ``lambda`` and its
options to a :class:`~skyhaul_opt.configuration.SolverOutput`. Methods that minimize relays
are verified at the target (default 1); methods with a fixed relay budget (which maximize
``lambda``) and demand-oblivious ones only need a valid, connected configuration (target 0)
unless a target is given.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from skyhaul_opt.configuration.model import SolverOutput
from skyhaul_opt.heuristics.min_drone import solve_min_drone
from skyhaul_opt.instance.model import Instance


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
    """

    name: str
    summary: str
    run: Callable[..., SolverOutput]
    measures_lambda: bool = False

    def maximizes_lambda(self, options: dict[str, Any]) -> bool:
        """Whether this run measures ``lambda`` instead of reaching a target with fewest relays."""
        return self.measures_lambda or options.get("budget") is not None

    def default_target(self, options: dict[str, Any]) -> float:
        """The target lambda the verifier checks when none is given."""
        return 0.0 if self.maximizes_lambda(options) else 1.0


def _min_drone(instance: Instance, target_lambda: float) -> SolverOutput:
    return solve_min_drone(instance)


def _two_step(instance: Instance, target_lambda: float, **options) -> SolverOutput:
    from skyhaul_opt.heuristics.two_step import solve_two_step

    return solve_two_step(instance, target_lambda, **options)


def _air_part(instance: Instance, target_lambda: float, **options) -> SolverOutput:
    from skyhaul_opt.heuristics.two_step import solve_two_step

    return solve_two_step(instance, target_lambda, contract=False, **options)


def _maxcap(instance: Instance, target_lambda: float, **options) -> SolverOutput:
    from skyhaul_opt.heuristics.maxcap import solve_maxcap

    return solve_maxcap(instance, target_lambda, **options)


def _steiner_mst(instance: Instance, target_lambda: float, **options) -> SolverOutput:
    from skyhaul_opt.heuristics.steiner_mst import solve_steiner_mst

    return solve_steiner_mst(instance, **options)


def _milp(instance: Instance, target_lambda: float, **options) -> SolverOutput:
    from skyhaul_opt.formulations.milp import MilpOptions, solve_milp

    return solve_milp(instance, target_lambda, MilpOptions(**options))


def _milp_steiner(instance: Instance, target_lambda: float, **options) -> SolverOutput:
    from skyhaul_opt.formulations.steiner import solve_milp_steiner

    return solve_milp_steiner(instance, options.get("grid"), options.get("settings"))


METHODS: dict[str, Method] = {
    m.name: m
    for m in (
        Method(
            "two-step",
            "SkyHaul (the paper's Alg. 1): radial step, then angular contraction",
            _two_step,
        ),
        Method("air-part", "the radial step alone (the paper's Air-Part baseline)", _air_part),
        Method(
            "maxcap",
            "one chain per session sized in isolation for full satisfaction (baseline)",
            _maxcap,
        ),
        Method(
            "steiner-mst",
            "minimum spanning tree with relays on long edges; ignores demands (baseline)",
            _steiner_mst,
            measures_lambda=True,
        ),
        Method(
            "min-drone",
            "no relays; the GS yaw that maximizes lambda (the paper's field baseline)",
            _min_drone,
            measures_lambda=True,
        ),
        Method(
            "milp",
            "exact DCR on a grid of sites and yaws (Pyomo/HiGHS); min relays, or max lambda"
            " with --budget",
            _milp,
        ),
        Method(
            "milp-steiner",
            "minimum Steiner points on the MILP grid, connectivity only (a bound)",
            _milp_steiner,
            measures_lambda=True,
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
