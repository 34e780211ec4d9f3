"""Command-line options of the solvers, and their translation into method options."""

from __future__ import annotations

import argparse
from typing import Any

from skyhaul_opt.configuration.files import read_solution
from skyhaul_opt.errors import InputError
from skyhaul_opt.formulations.grid import GridParameters
from skyhaul_opt.formulations.highs_backend import SolverSettings

GRID_DEFAULTS = GridParameters()


def add_method_arguments(parser: argparse.ArgumentParser) -> None:
    """Options for the MILP methods (grid, solver, variants)."""
    general = parser.add_argument_group("objective")
    general.add_argument(
        "--budget",
        type=int,
        default=None,
        help="maximize lambda with at most this many relays (instead of minimizing relays)",
    )
    grid = parser.add_argument_group("grid (milp, milp-steiner)")
    grid.add_argument("--grid", choices=("polar", "square"), default=GRID_DEFAULTS.kind)
    grid.add_argument(
        "--ring-step",
        type=float,
        default=GRID_DEFAULTS.ring_step_m,
        help=f"polar ring spacing, m (default {GRID_DEFAULTS.ring_step_m:g})",
    )
    grid.add_argument(
        "--angle-step",
        type=float,
        default=GRID_DEFAULTS.angle_step_deg,
        help=f"polar angular step, deg (default {GRID_DEFAULTS.angle_step_deg:g})",
    )
    grid.add_argument(
        "--square-step",
        type=float,
        default=GRID_DEFAULTS.square_step_m,
        help=f"square grid spacing, m (default {GRID_DEFAULTS.square_step_m:g})",
    )
    grid.add_argument(
        "--segment-step",
        type=float,
        default=GRID_DEFAULTS.segment_step_m,
        help="points along each GS-application segment every this many m"
        f" (0: none; default {GRID_DEFAULTS.segment_step_m:g})",
    )
    grid.add_argument(
        "--corridor",
        type=float,
        default=GRID_DEFAULTS.corridor_m,
        help="keep grid points within this distance of a GS-application segment,"
        f" m (default {GRID_DEFAULTS.corridor_m:g}; 0 or less: keep all)",
    )
    grid.add_argument(
        "--yaws",
        type=int,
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
    solver.add_argument("--time-limit", type=float, default=None, help="seconds")
    solver.add_argument("--mip-gap", type=float, default=None, help="relative gap to stop at")
    solver.add_argument("--threads", type=int, default=None)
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
        type=int,
        default=None,
        help="consider only solutions with at most this many relays",
    )


def _grid(args: argparse.Namespace) -> GridParameters:
    try:
        return GridParameters(
            kind=args.grid,
            ring_step_m=args.ring_step,
            angle_step_deg=args.angle_step,
            square_step_m=args.square_step,
            segment_step_m=args.segment_step,
            corridor_m=args.corridor if args.corridor and args.corridor > 0 else None,
            yaw_count=args.yaws,
        )
    except ValueError as exc:
        raise InputError("<argument>", "grid", str(exc)) from None


def _settings(args: argparse.Namespace) -> SolverSettings:
    for name in ("time_limit", "mip_gap"):
        value = getattr(args, name)
        if value is not None and value < 0:
            raise InputError(
                "<argument>", f"--{name.replace('_', '-')}", f"must be >= 0, got {value}"
            )
    if args.threads is not None and args.threads < 1:
        raise InputError("<argument>", "--threads", f"must be >= 1, got {args.threads}")
    return SolverSettings(args.time_limit, args.mip_gap, args.threads, log=not args.quiet)


def _used_milp_only(args: argparse.Namespace) -> list[str]:
    defaults = {
        "budget": None,
        "splittable": False,
        "write_model": None,
        "seed": [],
        "relay_limit": None,
        "build": "matrix",
        "solver": "highs",
    }
    return [f"--{k.replace('_', '-')}" for k, v in defaults.items() if getattr(args, k) != v]


def method_options(args: argparse.Namespace, auto_seeds) -> dict[str, Any]:
    """The options dict that ``skyhaul_opt.solve.solve`` passes to the chosen method.

    Parameters
    ----------
    args
        Parsed command line.
    auto_seeds
        ``auto_seeds(instance)`` returning seed configurations (called for ``milp`` unless
        ``--no-auto-seed``).
    """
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
            "report": None if args.quiet else print,
        }
    extra = _used_milp_only(args)
    if args.method == "milp-steiner":
        extra = [e for e in extra if e not in ("--solver",)] if args.solver == "highs" else extra
        if extra:
            raise InputError("<argument>", extra[0], "applies to --method milp only")
        return {"grid": _grid(args), "settings": _settings(args)}
    if extra:
        raise InputError("<argument>", extra[0], f"does not apply to --method {args.method}")
    return {}
