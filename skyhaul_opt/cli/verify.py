"""``skyhaul verify``: check a solution file against its instance with the verifier."""

from __future__ import annotations

import argparse
import sys

from skyhaul_opt.cli.arguments import LAMBDA
from skyhaul_opt.cli.registry import COMMANDS
from skyhaul_opt.configuration.files import read_solution
from skyhaul_opt.instance import read_instance
from skyhaul_opt.verifier import verify
from skyhaul_opt.verifier.render import render_report


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``verify`` subcommand."""
    parser = commands.add_parser(
        "verify",
        help=COMMANDS["verify"],
        description="Verify a configuration. Exit 0 when feasible, 1 when not.",
    )
    parser.add_argument("instance", help="instance file (JSON)")
    parser.add_argument("solution", help="solution or configuration file (JSON)")
    parser.add_argument(
        "--target-lambda",
        type=LAMBDA,
        default=None,
        help="target satisfaction in [0, 1] (default: the solution's own target_lambda)",
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the report; 0 when feasible, 1 when not."""
    instance = read_instance(args.instance)
    solution = read_solution(args.solution)
    target = solution.target_lambda if args.target_lambda is None else args.target_lambda
    # both in [0, 1]: the option's type and the solution file's schema check it
    if solution.instance and solution.instance != instance.name:
        print(
            f"warning: the solution is for instance {solution.instance!r}, not {instance.name!r}",
            file=sys.stderr,
        )
    report = verify(instance, solution.configuration, target=target)
    print(render_report(report))
    return 0 if report.feasible else 1
