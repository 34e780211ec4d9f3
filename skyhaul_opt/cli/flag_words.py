"""Library words to command-line words: an error's parameter names become the flags that set them.

The library's errors speak to Python callers: ``<argument>: target_lambda: must lie in [0, 1]``,
``use method='milp'``, ``raise max_grid_points``. The command line shows the same error in its
own words, ``<argument>: --target-lambda: ...``, ``use --method milp``, ``raise
--max-grid-points``. Three places carry a parameter name: the error's ``path`` (for an
``<argument>`` error), the first word of an output error's source (``out /tmp/x``), and the
problem text, where a name is translated when written ``name=value`` or when it has an
underscore (plain words such as ``method`` or ``out`` are left alone in prose).

The names come from the subcommand's parser (an option's destination is the parameter it sets)
and from the names a subcommand declares where they differ (``parser.set_defaults(
library_flags={"margin_s": "--margin"})``).
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Mapping

from skyhaul_opt.errors import InputError, SkyhaulError

_ASSIGNMENT = re.compile(r"\b([a-z][a-z0-9_]*)=('[^']*'|\"[^\"]*\"|[^\s,;)]+)")
_UNDERSCORED = re.compile(r"\b[a-z][a-z0-9]*(?:_[a-z0-9]+)+\b")


def option_flags(parser: argparse.ArgumentParser) -> dict[str, str]:
    """Each option's destination and its long flag (``target_lambda`` -> ``--target-lambda``)."""
    flags: dict[str, str] = {}
    # argparse lists a parser's options only in its (long-stable) _actions attribute
    for action in parser._actions:
        long = [s for s in action.option_strings if s.startswith("--")]
        if long and action.dest != argparse.SUPPRESS:
            flags.setdefault(action.dest, long[0])
    return flags


def command_flags(parser: argparse.ArgumentParser, args: argparse.Namespace) -> dict[str, str]:
    """The parameter names of a parsed subcommand and their flags."""
    return {**option_flags(parser), **getattr(args, "library_flags", {})}


def _value(text: str) -> str:
    return text[1:-1] if text[:1] in "'\"" and text[-1:] == text[:1] else text


def in_flags(text: str, flags: Mapping[str, str]) -> str:
    """``text`` with each parameter it names written as its flag."""

    def assignment(match: re.Match) -> str:
        name, value = match.group(1), match.group(2)
        if name not in flags:
            return match.group(0)
        flag = flags[name]
        return flag if value in ("True", "False") else f"{flag} {_value(value)}"

    text = _ASSIGNMENT.sub(assignment, text)
    return _UNDERSCORED.sub(lambda m: flags.get(m.group(0), m.group(0)), text)


def cli_message(error: SkyhaulError, flags: Mapping[str, str]) -> str:
    """The one line the command line prints for ``error``."""
    if not isinstance(error, InputError):
        return in_flags(str(error), flags)
    source, path = error.source, error.path
    if source == "<argument>":
        path = flags.get(path, path)
    else:
        first, _, rest = source.partition(" ")
        if rest and first in flags:
            source = f"{flags[first]} {rest}"
    where = f"{source}: {path}" if path else source
    return f"{where}: {in_flags(error.problem, flags)}"
