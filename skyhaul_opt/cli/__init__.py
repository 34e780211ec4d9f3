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
from importlib import import_module
from types import ModuleType

from skyhaul_opt import __version__
from skyhaul_opt.cli.flag_words import cli_message, command_flags
from skyhaul_opt.cli.registry import COMMANDS
from skyhaul_opt.errors import SkyhaulError


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line, like every other error."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _command_module(name: str) -> ModuleType:
    """The module of subcommand ``name`` (``export-mission``: ``cli/export_mission.py``)."""
    return import_module(f"skyhaul_opt.cli.{name.replace('-', '_')}")


def _named_command(argv: Sequence[str]) -> str | None:
    """The subcommand ``argv`` names: its first word that is not an option, if it is one."""
    words = [word for word in argv if not word.startswith("-")]
    return words[0] if words and words[0] in COMMANDS else None


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The parser of ``skyhaul`` for ``argv`` (default: the process arguments).

    The subcommand that ``argv`` names is registered in full (``solve``'s help shows the flags
    of the method in ``argv``); every other subcommand only by its name and help line, which
    is all that ``skyhaul --help`` and a misspelt command's error show.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = _Parser(
        prog="skyhaul",
        description="Plan an airborne 60 GHz UAV backhaul: solve, verify, plot.",
    )
    parser.add_argument("--version", action="version", version=f"skyhaul_opt {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    named = _named_command(argv)
    for name, summary in COMMANDS.items():
        if name != named:
            commands.add_parser(name, help=summary)
        elif name == "solve":
            _command_module(name).register(commands, argv)
        else:
            _command_module(name).register(commands)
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
