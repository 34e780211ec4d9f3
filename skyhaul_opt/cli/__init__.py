"""The ``skyhaul`` command line.

Exit codes: 0 success; 1 ``verify`` found the configuration infeasible; 2 bad input (a file,
a field or an argument; one line on stderr, never a traceback); 3 infeasible instance or no
configuration the verifier accepts; 4 a plan or mission that fails its safety or format
check (nothing is written).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from skyhaul_opt import __version__
from skyhaul_opt.cli import (
    bench,
    capacity,
    export_mission,
    generate,
    migrate,
    plot,
    replay,
    schema,
    solve,
    verify,
)
from skyhaul_opt.cli.flag_words import cli_message, command_flags
from skyhaul_opt.errors import SkyhaulError

COMMANDS = (
    solve,
    verify,
    plot,
    migrate,
    export_mission,
    replay,
    generate,
    bench,
    schema,
    capacity,
)


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line, like every other error."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The parser of ``skyhaul`` and its subcommands (``argv``: what ``solve --help`` shows)."""
    parser = _Parser(
        prog="skyhaul",
        description="Plan an airborne 60 GHz UAV backhaul: solve, verify, plot.",
    )
    parser.add_argument("--version", action="version", version=f"skyhaul_opt {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for command in COMMANDS:
        if command is solve:
            solve.register(commands, sys.argv[1:] if argv is None else argv)
        else:
            command.register(commands)
    return parser


def _chosen_parser(parser: argparse.ArgumentParser, args: argparse.Namespace):
    """The (sub-)subcommand's parser that parsed ``args`` (``capacity fit``: fit's)."""
    while True:
        # argparse keeps a parser's subcommands only in its (long-stable) _actions
        found = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        name = getattr(args, found[0].dest, None) if found else None
        if name is None:
            return parser
        parser = found[0].choices[name]


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``skyhaul`` with ``argv`` (default: the process arguments); return the exit code.

    An error is printed in the command line's words: the parameters it names become flags.
    """
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    try:
        return int(args.run(args))
    except SkyhaulError as exc:
        flags = command_flags(_chosen_parser(parser, args), args)
        print(cli_message(exc, flags), file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
