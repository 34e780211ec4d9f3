"""``skyhaul solve``: solve an instance file, verify, print a summary, write the solution."""

from __future__ import annotations

import argparse
import contextlib
import sys
from collections.abc import Sequence

from skyhaul_opt import logs
from skyhaul_opt.cli.arguments import LAMBDA
from skyhaul_opt.cli.method_flags import (
    add_method_flags,
    chosen_method,
    method_params,
    parameter_flags,
    work_limits,
)
from skyhaul_opt.cli.pareto import add_pareto_argument, pareto_targets, run_pareto
from skyhaul_opt.cli.registry import COMMANDS
from skyhaul_opt.configuration.files import write_solution
from skyhaul_opt.instance import read_instance
from skyhaul_opt.methods import DEFAULT_METHOD, METHODS
from skyhaul_opt.result import Result
from skyhaul_opt.safe_output import STDOUT, check_output_target
from skyhaul_opt.solving import solve


def register(commands: argparse._SubParsersAction, argv: Sequence[str] | None = None) -> None:
    """Add the ``solve`` subcommand, its help showing the flags of the method in ``argv``."""
    methods = "\n".join(f"  {m.name:<13} {m.summary}" for m in METHODS.values())
    shown = chosen_method(argv)
    parser = commands.add_parser(
        "solve",
        help=COMMANDS["solve"],
        description=f"Solve an instance and verify the result.\n\nmethods:\n{methods}\n\n"
        f"The parameters below are those of --method {shown}; skyhaul solve --method NAME"
        " --help lists another method's.",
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
    add_method_flags(parser, shown)
    add_pareto_argument(parser)
    parser.set_defaults(run=run, library_flags=parameter_flags())


def run_options(args: argparse.Namespace) -> dict:
    """The keyword arguments of :func:`skyhaul_opt.solve` that the command line sets."""
    # the solver's own log is written to standard output, so it is off when that carries the
    # solution file
    return {
        "params": method_params(args),
        "limits": work_limits(args),
        "solver_log": not args.quiet and args.output != STDOUT,
    }


def shown_lines(args: argparse.Namespace):
    """Where the run's lines go: progress to standard error, the MILP's to standard output.

    When standard output carries the solution file, the MILP's lines go to standard error
    too; with ``--quiet`` nothing is shown.
    """
    if args.quiet:
        return contextlib.nullcontext()
    stream = sys.stderr if args.output == STDOUT else sys.stdout
    return logs.shown({logs.PROGRESS: sys.stderr, logs.MILP: stream})


def run(args: argparse.Namespace) -> int:
    """Solve, print the summary, write the solution."""
    # refuse an output that cannot be written before any work (it is checked again at write)
    if args.pareto is not None:
        pareto_targets(args)
    if args.output is not None:
        check_output_target(args.output, "--output", allow_stdout=True)
    options = run_options(args)
    write_model = getattr(options["params"], "write_model", None)
    if write_model:
        check_output_target(write_model, "--write-model")
        check_output_target(f"{write_model}.map.json", "--write-model")
    instance = read_instance(args.instance)
    with shown_lines(args):
        if args.pareto is not None:
            return run_pareto(args, instance, options)
        result = solve(instance, args.method, target_lambda=args.target_lambda, **options)
    # below the target the best verified configuration is written and summarized; the exit
    # says the target was not met (3), with the best lambda and the bound in the message
    if result.solution is not None:
        _deliver(result, args)
    result.raise_for_status()
    return 0


def _deliver(result: Result, args: argparse.Namespace) -> None:
    """Write the solution file (when asked) and print the summary (unless quiet)."""
    if args.output is not None:
        write_solution(result.to_solution(), args.output, option="--output", allow_stdout=True)
    if not args.quiet:
        # on standard error when the solution goes to standard output
        stream = sys.stderr if args.output == STDOUT else sys.stdout
        written = args.output and args.output != STDOUT
        tail = f"\n\nsolution written to {args.output}" if written else ""
        print(result.summary() + tail, file=stream)
