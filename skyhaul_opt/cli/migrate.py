"""``skyhaul migrate``: a collision-free migration plan between two configurations."""

from __future__ import annotations

import argparse
import sys

from skyhaul_opt.cli.arguments import point
from skyhaul_opt.cli.registry import COMMANDS
from skyhaul_opt.configuration.files import read_solution
from skyhaul_opt.errors import InputError, NoSolutionError
from skyhaul_opt.instance import read_instance
from skyhaul_opt.migration import plan_migration, write_plan
from skyhaul_opt.migration.matching import METHODS
from skyhaul_opt.safe_output import STDOUT, check_output_target
from skyhaul_opt.verifier import verify


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``migrate`` subcommand."""
    parser = commands.add_parser(
        "migrate",
        help=COMMANDS["migrate"],
        description="Plan the migration from OLD to NEW (M2BM matching, conflict colouring,"
        " altitude layers, three phases), check it, and write it. With --from-ground, give"
        " only NEW: an initial deployment from the depot.",
    )
    parser.add_argument("instance", help="instance of the NEW configuration (altitudes, flight)")
    parser.add_argument(
        "configurations", nargs="+", metavar="OLD NEW", help="solution or configuration files"
    )
    parser.add_argument(
        "-o",
        "--output",
        required=True,
        help="plan file to write (JSON, atomically; - for standard output, which then carries"
        " only the plan: the summary goes to standard error)",
    )
    parser.add_argument(
        "--from-ground",
        action="store_true",
        help="initial deployment: every UAV takes off from the depot",
    )
    parser.add_argument(
        "--depot",
        type=point,
        default=None,
        metavar="X,Y",
        help="ground point (m) where extra relays launch or land (default: the GS take-off"
        " point 0,0; with several GSs, the depot of the GS in use the matching prefers)",
    )
    parser.add_argument(
        "--matching",
        choices=METHODS,
        default="threshold",
        help="M2BM first pass: fast threshold search or the paper's algorithm",
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Plan, check, write and summarize."""
    check_output_target(args.output, "--output", allow_stdout=True)  # before any work
    instance = read_instance(args.instance)
    expected = 1 if args.from_ground else 2
    if len(args.configurations) != expected:
        what = "NEW" if args.from_ground else "OLD and NEW"
        raise InputError("<argument>", "configurations", f"give {what}")
    new = read_solution(args.configurations[-1]).configuration
    old = None if args.from_ground else read_solution(args.configurations[0]).configuration
    report = verify(instance, new, target=0.0, fairness=False)
    if not report.feasible:
        raise NoSolutionError(
            f"{args.configurations[-1]}: the new configuration is not valid for"
            f" {instance.source}: {'; '.join(report.reasons)}"
        )
    plan = plan_migration(instance, old, new, args.depot, args.matching)
    write_plan(plan, args.output, option="--output", allow_stdout=True)
    stream = sys.stderr if args.output == STDOUT else sys.stdout
    for line in _summary(plan, args.output):
        print(line, file=stream)
    return 0


def _gs_lines(plan) -> list[str]:
    """With several GSs (not from the ground): which GS UAVs launch or land at their sites."""
    stations = [m for m in plan.moves.moves if m.role == "gs"]
    if len(stations) < 2 or all(m.start_on_ground for m in stations):
        return []
    return [
        f"gs          {m.vehicle} {'launches' if m.start_on_ground else 'lands'} at its site"
        for m in stations
        if m.start_on_ground or m.end_on_ground
    ]


def _summary(plan, output: str) -> list[str]:
    """The plan in a few lines."""
    relays = plan.moves.relay_moves
    moved = [m for m in relays if m.length > 1e-9]
    launched = sum(m.start_on_ground for m in relays)
    landed = sum(m.end_on_ground for m in relays)
    apps = [m for m in plan.moves.moves if m.role == "application" and m.moves]
    layers = ", ".join(f"{j:+d}" for j in plan.layers_used)
    lines = [
        f"moves       {len(moved)} relays ({launched} launch, {landed} land),"
        f" {len(apps)} applications",
        *_gs_lines(plan),
        f"bottleneck  {plan.moves.matching.bottleneck:.1f} m (total"
        f" {plan.moves.matching.total:.1f} m, {plan.moves.method})",
        f"layers      {plan.colouring.colours} ({layers}; {plan.colouring.method})",
    ]
    lines += [f"phase       {name}: {start:.1f} - {end:.1f} s" for name, start, end in plan.phases]
    lines.append(f"makespan    {plan.makespan:.1f} s")
    error = plan.safety.altitude_error
    off = f", each vehicle up to {error:g} m off its altitude" if error > 0 else ""
    lines.append(
        f"separation  {plan.safety.min_separation:.2f} m at least{off} (safety distance"
        f" {plan.safety.safety:g} m)"
    )
    if output != STDOUT:
        lines.append(f"plan written to {output}")
    return lines
