"""``skyhaul solve``: solve an instance file, verify, print a summary, write the solution."""

from __future__ import annotations

import argparse
import contextlib
import sys

from skyhaul_opt.cli.arguments import LAMBDA
from skyhaul_opt.cli.method_options import (
    add_method_arguments,
    add_work_limit_arguments,
    method_options,
)
from skyhaul_opt.cli.pareto import add_pareto_argument, pareto_targets, run_pareto
from skyhaul_opt.configuration.files import write_solution
from skyhaul_opt.errors import SkyhaulError, TargetNotMetError
from skyhaul_opt.instance import read_instance
from skyhaul_opt.methods import DEFAULT_METHOD, METHODS
from skyhaul_opt.safe_output import STDOUT, check_output_target
from skyhaul_opt.solve import solve
from skyhaul_opt.verifier.render import sessions_table


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``solve`` subcommand."""
    methods = "\n".join(f"  {m.name:<13} {m.summary}" for m in METHODS.values())
    parser = commands.add_parser(
        "solve",
        help="solve an instance file",
        description=f"Solve an instance and verify the result.\n\nmethods:\n{methods}",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("instance", help="instance file (JSON)")
    parser.add_argument(
        "--method", default=DEFAULT_METHOD, choices=sorted(METHODS), help="the solver"
    )
    parser.add_argument(
        "-o",
        "--output",
        help="write the solution file here (atomically; - for standard output, which then"
        " carries only the solution: the summary goes to standard error)",
    )
    parser.add_argument(
        "--target-lambda",
        type=LAMBDA,
        default=None,
        help="satisfaction the configuration must reach, in [0, 1] (default: 1 when minimizing"
        " relays, 0 for fixed-budget methods such as min-drone or --budget)",
    )
    parser.add_argument("--quiet", action="store_true", help="print nothing but errors")
    add_method_arguments(parser)
    add_work_limit_arguments(parser)
    add_pareto_argument(parser)
    parser.set_defaults(run=run)


def _auto_seeds(instance, target_lambda, args):
    """Configurations the MILP is seeded with: MinDrone's and the two-step heuristic's.

    Both run through :func:`skyhaul_opt.solve.solve`, so that they are checked (a one-radio
    relay instance gets no two-step seed instead of a crash), bounded by the work limits and
    verified. With a relay budget the two-step seed is two-step's own budget solution (the
    most ``lambda`` it reaches with at most ``budget`` relays), so that the MILP starts from
    what the heuristic achieves under the same variant. ``--time-limit`` bounds this
    heuristic run too (and then the MILP solver).
    """
    seeds = []
    # a seed the verifier rejects (MinDrone leaving a session unconnected, two-step reaching
    # no configuration at this target) is simply no seed: the MILP then decides alone
    with contextlib.suppress(SkyhaulError):
        seeds.append(solve(instance, "min-drone", 0.0)[0].configuration)
    options = {"budget": args.budget, "time_limit": args.time_limit}
    options["progress"] = None if args.quiet else _seed_progress
    with contextlib.suppress(SkyhaulError):
        target = None if args.budget is not None else target_lambda
        seeds.append(solve(instance, "two-step", target, options)[0].configuration)
    return seeds


def _seed_progress(line: str) -> None:
    print(f"seed: {line}", file=sys.stderr, flush=True)


def _grid_line(grid: dict) -> str:
    """The MILP's discretization in a few words: the grid that "optimal" refers to."""
    if grid.get("kind") == "square":
        points = f"square {grid['square_step_m']:g} m"
    else:
        points = f"polar rings {grid['ring_step_m']:g} m x {grid['angle_step_deg']:g} deg"
    extras = []
    if grid.get("segment_step_m"):
        extras.append(f"segment points every {grid['segment_step_m']:g} m")
    corridor = grid.get("corridor_m")
    extras.append(f"corridor {corridor:g} m" if corridor else "no corridor")
    extras.append(f"{grid['yaw_count']} yaws per period")
    return f"grid      {points}, " + ", ".join(extras) + ", plus the seeds' sites and yaws"


def _milp_lines(statistics: dict) -> list[str]:
    status = statistics.get("status")
    if status == "optimal":
        line = "optimal on its grid (proven)"
    elif status == "time_limit":
        gap = statistics.get("gap")
        line = "time limit, not proven optimal on its grid" + (
            f", gap {gap:.1%}" if gap is not None else ""
        )
    else:
        line = str(status)
    lines = [f"status    {line}"]
    if statistics.get("grid"):
        lines.append(_grid_line(statistics["grid"]))
    if statistics.get("bound") is not None:
        lines.append(f"bound     {statistics['bound']:g}")
    parts = [
        f"{name} {statistics[key]:.2f} s"
        for name, key in (
            ("tables", "tables_seconds"),
            ("build", "build_seconds"),
            ("handoff", "handoff_seconds"),
            ("solve", "milp_seconds"),
        )
        if statistics.get(key) is not None
    ]
    if parts:
        lines.append("split     " + ", ".join(parts))
    return lines


def run(args: argparse.Namespace) -> int:
    """Solve, print the summary, write the solution."""
    # refuse an output that cannot be written before any work (it is checked again at write)
    if args.pareto is not None:
        pareto_targets(args)
    if args.output is not None:
        check_output_target(args.output, "--output", allow_stdout=True)
    if args.write_model:
        check_output_target(args.write_model, "--write-model")
        check_output_target(f"{args.write_model}.map.json", "--write-model")
    instance = read_instance(args.instance)
    target = 1.0 if args.target_lambda is None else args.target_lambda
    options = method_options(args, lambda: _auto_seeds(instance, target, args))
    if args.pareto is not None:
        return run_pareto(args, instance, options)
    try:
        solution, report = solve(
            instance, args.method, target_lambda=args.target_lambda, options=options
        )
    except TargetNotMetError as error:
        # the best verified configuration is written and summarized; the exit says the
        # target was not met (3), with the best lambda and the bound in the message
        if error.solution is None:
            raise
        _deliver(instance, error.solution, error.report, args)
        raise
    _deliver(instance, solution, report, args)
    return 0


def _deliver(instance, solution, report, args: argparse.Namespace) -> None:
    """Write the solution file (when asked) and print the summary (unless quiet)."""
    if args.output is not None:
        write_solution(solution, args.output, option="--output", allow_stdout=True)
    if not args.quiet:
        _print_summary(instance, solution, report, args.output)


def _print_summary(instance, solution, report, output: str | None) -> None:
    """The summary on standard output, or on standard error when the solution goes there."""
    stream = sys.stderr if output == STDOUT else sys.stdout
    sessions = len(instance.sessions)
    lines = [
        f"instance  {instance.name} ({len(instance.applications)} applications, "
        f"{sessions} sessions)",
        f"method    {solution.method}",
    ]
    if "status" in solution.statistics:
        lines += _milp_lines(solution.statistics)
    lines.append(f"relays    {report.relay_count}")
    requested = solution.statistics.get("requested_target_lambda")
    if solution.statistics.get("target_met") is False and requested is not None:
        target = f"target {requested:g} not met; built for {solution.target_lambda:.4g}"
    else:
        target = f"target {solution.target_lambda:g}"
    lines.append(f"lambda    {report.lam:.4f} ({target})")
    if report.traffic_satisfaction is not None:
        lines.append(f"traffic   {report.traffic_satisfaction:.1%} of demand (max-min fair)")
    lines.append(f"time      {solution.statistics['solve_seconds']:.3f} s")
    lines += ["", sessions_table(report)]
    if output and output != STDOUT:
        lines.append(f"\nsolution written to {output}")
    print("\n".join(lines), file=stream)
