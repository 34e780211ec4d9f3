"""``skyhaul generate``: write a benchmark suite's instance files."""

from __future__ import annotations

import argparse

from skyhaul_opt.cli.arguments import SEED
from skyhaul_opt.cli.bench import folder
from skyhaul_opt.suites import SUITES, generate_suite, write_suite


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``generate`` subcommand."""
    parser = commands.add_parser(
        "generate",
        help="write a benchmark suite (deterministic in its seed)",
        description="Generate a benchmark suite: small (48 instances for the optimality-gap"
        " benchmark) or paradise (420 instances: the paper's simulation on synthetic zones)."
        " See instances/README.md.",
    )
    parser.add_argument("suite", choices=sorted(SUITES), help="which suite")
    parser.add_argument(
        "--out", type=folder, required=True, help="folder to write (created if missing)"
    )
    parser.add_argument(
        "--seed", type=SEED, default=1, help="random seed, 0 to 2**32 - 1 (default 1)"
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Generate, validate and write."""
    documents = generate_suite(args.suite, args.seed)
    manifest = write_suite(args.suite, documents, args.out, args.seed)
    print(f"{len(documents)} instances of {args.suite} (seed {args.seed}) written; {manifest}")
    return 0
