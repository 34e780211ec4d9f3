"""``skyhaul generate``: write a benchmark suite's instance files."""

from __future__ import annotations

import argparse

from skyhaul_opt.cli.arguments import SEED
from skyhaul_opt.cli.bench import folder
from skyhaul_opt.cli.registry import COMMANDS
from skyhaul_opt.suites import SUITES, generate_suite, write_suite
from skyhaul_opt.suites.generate import paradise_variant
from skyhaul_opt.suites.paradise import GsRadios, parse_gs_radios


def gs_radios(text: str) -> GsRadios:
    """An argparse type for a GS radio rule (one line naming ``--gs-radios``, exit 2)."""
    try:
        return parse_gs_radios(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


gs_radios.__name__ = "rule"  # argparse names the type in its fallback message


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``generate`` subcommand."""
    parser = commands.add_parser(
        "generate",
        help=COMMANDS["generate"],
        description="Generate a benchmark suite: small (48 instances for the optimality-gap"
        " benchmark) or paradise (420 instances: the paper's simulation on synthetic zones,"
        " with an unlimited GS); paradise-enough, paradise-enough1 and paradise-enough2 are"
        " the same draws with ceil(total demand / radio cap) + 0, 1 or 2 evenly spaced GS"
        " radios. See instances/README.md.",
    )
    parser.add_argument("suite", choices=sorted(SUITES), help="which suite")
    parser.add_argument(
        "--out", type=folder, required=True, help="folder to write (created if missing)"
    )
    parser.add_argument(
        "--seed", type=SEED, default=1, help="random seed, 0 to 2**32 - 1 (default 1)"
    )
    parser.add_argument(
        "--gs-radios",
        type=gs_radios,
        metavar="RULE",
        help="paradise suites only: the GS's radios, unlimited, enough (ceil(total demand /"
        " radio cap)), enough+K or N (default: the suite's own rule); the suite is named after"
        " the rule, e.g. paradise-enough1 or paradise-gs4",
    )
    parser.set_defaults(run=run, library_flags={"folder": "--out"})  # write_suite's name


def run(args: argparse.Namespace) -> int:
    """Generate, validate and write."""
    name, arguments = args.suite, args.suite
    if args.gs_radios is not None:
        rule = paradise_variant(args.suite, args.gs_radios)
        name, arguments = rule.suite, rule.arguments
    documents = generate_suite(args.suite, args.seed, args.gs_radios)
    manifest = write_suite(name, documents, args.out, args.seed, arguments)
    print(f"{len(documents)} instances of {name} (seed {args.seed}) written; {manifest}")
    return 0
