"""The parameters of the exact methods: the DCR MILP (``milp``) and the grid Steiner bound.

Each field declares its default, unit, range and ``skyhaul solve`` flag
(:func:`skyhaul_opt.params.parameter`); the grid's own fields are
:class:`~skyhaul_opt.formulations.grid.GridParameters`'.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from skyhaul_opt.configuration.files import read_solution
from skyhaul_opt.configuration.model import Configuration
from skyhaul_opt.formulations.grid import GridParameters
from skyhaul_opt.heuristics.params import MAX_RELAYS, MAX_SECONDS, budget, gs_cost
from skyhaul_opt.params import Params, parameter

MAX_THREADS = 256
BUILDS = ("matrix", "pyomo")


def solver_time_limit() -> Any:
    """The MILP solver's ``time_limit``."""
    return parameter(
        None,
        help="the MILP solver's time limit, > 0 and at most a week (and, apart, its automatic"
        " two-step seed's; building the tables is bounded by the work limits)",
        unit="s",
        above=0.0,
        maximum=MAX_SECONDS,
    )


def mip_gap() -> Any:
    """The relative gap at which the solver stops."""
    return parameter(None, help="relative gap to stop at, in [0, 1]", minimum=0.0, maximum=1.0)


def threads() -> Any:
    """The solver's threads."""
    return parameter(
        None, help="solver threads (default: the solver's)", minimum=1, maximum=MAX_THREADS,
        integer=True,
    )  # fmt: skip


@dataclass(frozen=True)
class MilpParams(Params):
    """Parameters of ``milp`` (exact DCR on a grid of sites and yaws, Pyomo/HiGHS)."""

    grid: GridParameters = parameter(  # noqa: RUF009 (a field: a fresh default per object)
        factory=GridParameters, help="the grid of candidate sites and yaws the MILP is exact on"
    )
    budget: int | None = budget()
    splittable: bool = parameter(
        False, help="splittable routing: sessions may split over several paths"
    )
    build: str = parameter(
        "matrix",
        help="build the model from numpy arrays (matrix) or with Pyomo (pyomo)",
        choices=BUILDS,
    )
    solver: str = parameter(
        "highs", help="highs, or any solver Pyomo knows (gurobi, cplex, scip, cbc)"
    )
    time_limit: float | None = solver_time_limit()
    mip_gap: float | None = mip_gap()
    threads: int | None = threads()
    seeds: tuple[Configuration, ...] = parameter(
        (),
        help="configurations whose relays and yaws are added to the grid exactly; the best one"
        " warm-starts the solver (on the command line: a solution file, repeatable)",
        flag="--seed",
        repeated=True,
        metavar="SOLUTION",
        read=lambda path: read_solution(path).configuration,
    )
    auto_seed: bool = parameter(
        True,
        help="seed the MILP with the built-in heuristics' configurations (MinDrone's and"
        " two-step's, each verified)",
        negated=True,
        flag_help="do not seed the MILP with the built-in heuristics' configurations",
    )
    write_model: str | None = parameter(
        None,
        help="write the MILP (.mps or .lp) and FILE.map.json (variable meanings)",
        metavar="FILE",
    )
    relay_limit: int | None = parameter(
        None,
        help="consider only solutions with at most this many relays",
        minimum=0,
        maximum=MAX_RELAYS,
        integer=True,
    )
    lower_bounds: bool = parameter(
        False,
        help="minimum relays: add the chain bound and the grid Steiner optimum on this grid as"
        " a floor, so that the solver proves optimality as soon as an incumbent meets it",
    )
    gs_cost: float = gs_cost()


@dataclass(frozen=True)
class MilpSteinerParams(Params):
    """Parameters of ``milp-steiner`` (minimum Steiner points on the MILP grid, a bound)."""

    grid: GridParameters = parameter(  # noqa: RUF009 (a field: a fresh default per object)
        factory=GridParameters, help="the grid of candidate sites and yaws the MILP is exact on"
    )
    time_limit: float | None = solver_time_limit()
    mip_gap: float | None = mip_gap()
    threads: int | None = threads()
