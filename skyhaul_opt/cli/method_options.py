"""Command-line options of the solvers, and their translation into method options."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from collections.abc import Callable
from typing import Any

from skyhaul_opt.cli.arguments import MAX_LENGTH_M, SECONDS, integer, real
from skyhaul_opt.configuration.files import read_solution
from skyhaul_opt.errors import InputError
from skyhaul_opt.formulations.grid import GridParameters
from skyhaul_opt.formulations.highs_backend import SolverSettings
from skyhaul_opt.methods import METHODS
from skyhaul_opt.safe_output import STDOUT
from skyhaul_opt.workload import WorkLimits

GRID_DEFAULTS = GridParameters()

# Ranges of the options (docs/formats.md); lengths up to MAX_LENGTH_M, as for positions. Grid
# spacings below these are no finer a discretization (sites closer than 10 cm, yaws closer than
# a hundredth of a degree are the same site and yaw to a 60 GHz link); the work estimate
# (skyhaul_opt/workload.py) then bounds what the spacings that remain would build.
MIN_GRID_STEP_M = 0.1
MIN_ANGLE_STEP_DEG = 0.01
MAX_RELAYS = 10_000
MAX_YAWS = 360
MAX_THREADS = 256


WORK_LIMIT_HELP = {
    "max_estimated_relays": "relays a chain method must place at least (the chain bound, a"
    " lower bound: the relays placed can be several times more)",
    "max_yaw_candidates": "GS yaws the radial step or maxcap may try",
    "max_grid_points": "candidate points of the MILP grid",
    "max_table_mib": "memory of the MILP's grid filter and tables, MiB",
}
MAX_WORK_LIMIT = 1e9


def add_method_arguments(parser: argparse.ArgumentParser) -> None:
    """Options for the MILP methods (grid, solver, variants)."""
    general = parser.add_argument_group("objective and heuristics")
    general.add_argument(
        "--budget",
        type=integer(0, MAX_RELAYS),
        default=None,
        help="maximize lambda with at most this many relays (two-step, air-part, milp)",
    )
    general.add_argument(
        "--yaw-step",
        type=real(above=0.0, maximum=360.0),
        default=1.0,
        help="spacing of the uniform part of the GS yaw search, deg, in (0, 360] (two-step,"
        " air-part, maxcap; default 1; the alignments and the midpoints between sector"
        " changes are always tried too)",
    )
    general.add_argument(
        "--no-refine",
        action="store_true",
        help="contract only at the paper's candidate points (two-step)",
    )
    general.add_argument(
        "--max-hop",
        type=real(above=0.0, maximum=MAX_LENGTH_M),
        default=None,
        help="longest link of steiner-mst, m (default: the aligned range at the threshold)",
    )
    grid = parser.add_argument_group("grid (milp, milp-steiner)")
    grid.add_argument("--grid", choices=("polar", "square"), default=GRID_DEFAULTS.kind)
    grid.add_argument(
        "--ring-step",
        type=real(MIN_GRID_STEP_M, MAX_LENGTH_M),
        default=GRID_DEFAULTS.ring_step_m,
        help=f"polar ring spacing, m (default {GRID_DEFAULTS.ring_step_m:g})",
    )
    grid.add_argument(
        "--angle-step",
        type=real(MIN_ANGLE_STEP_DEG, 360.0),
        default=GRID_DEFAULTS.angle_step_deg,
        help=f"polar angular step, deg (default {GRID_DEFAULTS.angle_step_deg:g})",
    )
    grid.add_argument(
        "--square-step",
        type=real(MIN_GRID_STEP_M, MAX_LENGTH_M),
        default=GRID_DEFAULTS.square_step_m,
        help=f"square grid spacing, m (default {GRID_DEFAULTS.square_step_m:g})",
    )
    grid.add_argument(
        "--segment-step",
        type=real(0.0, MAX_LENGTH_M),
        default=GRID_DEFAULTS.segment_step_m,
        help="points along each GS-application segment every this many m"
        f" (0: none; default {GRID_DEFAULTS.segment_step_m:g})",
    )
    grid.add_argument(
        "--corridor",
        type=real(0.0, MAX_LENGTH_M),
        default=GRID_DEFAULTS.corridor_m,
        help="keep grid points within this distance of a GS-application segment,"
        f" m (default {GRID_DEFAULTS.corridor_m:g}; 0: keep all)",
    )
    grid.add_argument(
        "--yaws",
        type=integer(1, MAX_YAWS),
        default=GRID_DEFAULTS.yaw_count,
        help=f"yaws per symmetry period (default {GRID_DEFAULTS.yaw_count})",
    )
    grid.add_argument(
        "--seed",
        action="append",
        default=[],
        metavar="SOLUTION",
        help="a solution file whose relays and yaws are added to the grid exactly"
        " (repeatable); the best one warm-starts the solver",
    )
    grid.add_argument(
        "--no-auto-seed",
        action="store_true",
        help="do not seed the MILP with the built-in heuristics' configurations",
    )
    solver = parser.add_argument_group("solver (milp, milp-steiner)")
    solver.add_argument(
        "--solver",
        default="highs",
        help="highs (default) or any solver Pyomo knows (gurobi, cplex, scip, cbc)",
    )
    solver.add_argument(
        "--build",
        choices=("matrix", "pyomo"),
        default="matrix",
        help="build the model from numpy arrays (default) or with Pyomo",
    )
    solver.add_argument(
        "--time-limit",
        type=SECONDS,
        default=None,
        help="seconds, > 0 (at most a week): the MILP solver's limit (and, apart, its"
        " automatic two-step seed's; building the tables is bounded by the work limits);"
        " two-step, air-part and maxcap stop their searches then and return the best"
        " verified configuration found",
    )
    solver.add_argument(
        "--mip-gap", type=real(0.0, 1.0), default=None, help="relative gap to stop at, in [0, 1]"
    )
    solver.add_argument("--threads", type=integer(1, MAX_THREADS), default=None)
    solver.add_argument(
        "--splittable",
        action="store_true",
        help="splittable routing: sessions may split over several paths",
    )
    solver.add_argument(
        "--write-model",
        metavar="FILE",
        help="write the MILP (.mps or .lp) and FILE.map.json (variable meanings)",
    )
    solver.add_argument(
        "--relay-limit",
        type=integer(0, MAX_RELAYS),
        default=None,
        help="consider only solutions with at most this many relays",
    )


def add_work_limit_arguments(parser: argparse.ArgumentParser) -> None:
    """The work limits every method is checked against before it builds anything."""
    limits = parser.add_argument_group(
        "work limits (every method; a run whose estimate exceeds one is refused before any work)"
    )
    for item in dataclasses.fields(WorkLimits):
        limits.add_argument(
            f"--{item.name.replace('_', '-')}",
            type=real(above=0.0, maximum=MAX_WORK_LIMIT),
            default=None,
            metavar="N",
            help=f"{WORK_LIMIT_HELP[item.name]} (default {item.default:g})",
        )


def _grid(args: argparse.Namespace) -> GridParameters:
    try:
        return GridParameters(
            kind=args.grid,
            ring_step_m=args.ring_step,
            angle_step_deg=args.angle_step,
            square_step_m=args.square_step,
            segment_step_m=args.segment_step,
            corridor_m=args.corridor or None,
            yaw_count=args.yaws,
        )
    except ValueError as exc:
        raise InputError("<argument>", "grid", str(exc)) from None


def _reporter(args: argparse.Namespace) -> Callable[[str], None]:
    """Where the MILP's own lines go: standard error when the solution goes to standard output."""
    stream = sys.stderr if args.output == STDOUT else sys.stdout
    return lambda line: print(line, file=stream)


def _progress(line: str) -> None:
    """A long heuristic run's progress line, on standard error (``--quiet`` turns it off)."""
    print(line, file=sys.stderr, flush=True)


def _settings(args: argparse.Namespace) -> SolverSettings:
    # the values were range-checked when the command line was parsed
    # the solver's log is written to standard output, which then carries the solution file
    log = not args.quiet and args.output != STDOUT
    return SolverSettings(args.time_limit, args.mip_gap, args.threads, log=log)


# Options each method accepts, beyond --target-lambda and --quiet.
# The heuristics that search (Method.timed) also take --time-limit; min-drone and steiner-mst
# make one bounded pass (their size is checked against the work limits).
HEURISTIC_OPTIONS = {
    name: options | ({"time_limit"} if METHODS[name].timed else set())
    for name, options in {
        "min-drone": set(),
        "two-step": {"budget", "yaw_step", "no_refine"},
        "air-part": {"budget", "yaw_step"},
        "maxcap": {"yaw_step"},
        "steiner-mst": {"max_hop"},
        "lns": set(),
    }.items()
}
DEFAULTS = {
    "budget": None,
    "yaw_step": 1.0,
    "no_refine": False,
    "max_hop": None,
    "splittable": False,
    "write_model": None,
    "seed": [],
    "relay_limit": None,
    "build": "matrix",
    "solver": "highs",
    "time_limit": None,
    "mip_gap": None,
    "threads": None,
    "no_auto_seed": False,
    "grid": GRID_DEFAULTS.kind,
    "ring_step": GRID_DEFAULTS.ring_step_m,
    "angle_step": GRID_DEFAULTS.angle_step_deg,
    "square_step": GRID_DEFAULTS.square_step_m,
    "segment_step": GRID_DEFAULTS.segment_step_m,
    "corridor": GRID_DEFAULTS.corridor_m,
    "yaws": GRID_DEFAULTS.yaw_count,
}
GRID_OPTIONS = {
    "grid",
    "ring_step",
    "angle_step",
    "square_step",
    "segment_step",
    "corridor",
    "yaws",
}
SOLVER_OPTIONS = {"time_limit", "mip_gap", "threads"}
MILP_OPTIONS = (
    GRID_OPTIONS
    | SOLVER_OPTIONS
    | {
        "budget",
        "splittable",
        "write_model",
        "seed",
        "relay_limit",
        "build",
        "solver",
        "no_auto_seed",
    }
)
ACCEPTED = {
    **HEURISTIC_OPTIONS,
    "milp": MILP_OPTIONS,
    "milp-steiner": GRID_OPTIONS | SOLVER_OPTIONS,
}


def _refuse_foreign(args: argparse.Namespace) -> None:
    for name, default in DEFAULTS.items():
        if getattr(args, name) != default and name not in ACCEPTED[args.method]:
            option = f"--{name.replace('_', '-')}"
            raise InputError("<argument>", option, f"does not apply to --method {args.method}")


def method_options(args: argparse.Namespace, auto_seeds) -> dict[str, Any]:
    """The options dict that ``skyhaul_opt.solve.solve`` passes to the chosen method.

    Parameters
    ----------
    args
        Parsed command line.
    auto_seeds
        ``auto_seeds()`` returning seed configurations (called for ``milp`` unless
        ``--no-auto-seed``).

    Raises
    ------
    InputError
        For an option the chosen method does not take, or a bad value.
    """
    _refuse_foreign(args)
    limits = {
        name: getattr(args, name)
        for name in WorkLimits.names()
        if getattr(args, name, None) is not None
    }
    if args.method == "milp":
        seeds = tuple(read_solution(path).configuration for path in args.seed)
        if not args.no_auto_seed:
            seeds = seeds + tuple(auto_seeds())
        return {
            "grid": _grid(args),
            "budget": args.budget,
            "splittable": args.splittable,
            "build": args.build,
            "solver": args.solver,
            "settings": _settings(args),
            "seeds": seeds,
            "write_model": args.write_model,
            "relay_limit": args.relay_limit,
            "report": None if args.quiet else _reporter(args),
            **limits,
        }
    if args.method == "milp-steiner":
        return {"grid": _grid(args), "settings": _settings(args), **limits}
    options: dict[str, Any] = dict(limits)
    if "time_limit" in HEURISTIC_OPTIONS[args.method]:
        if args.time_limit is not None:  # otherwise the method's own default (lns: 25 s)
            options["time_limit"] = args.time_limit
        options["progress"] = None if args.quiet else _progress
    if args.method in ("two-step", "air-part"):
        options.update(budget=args.budget, yaw_step_deg=args.yaw_step)
    if args.method == "two-step":
        options["refine"] = not args.no_refine
    if args.method == "maxcap":
        options["yaw_step_deg"] = args.yaw_step
    if args.method == "steiner-mst":
        options["max_hop_m"] = args.max_hop
    return options
