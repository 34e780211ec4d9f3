"""The command line shows the library's errors in its own words: parameter names become flags.

The library's errors name parameters (``max_grid_points``, ``sync='utc'``); these tests prove
that ``skyhaul`` prints the flag that sets each one, in the error's path, in an output error's
source and in the problem text, and leaves prose and unknown names alone.
"""

from __future__ import annotations

import pytest

from skyhaul_opt.cli import build_parser
from skyhaul_opt.cli.flag_words import cli_message, in_flags, option_flags
from skyhaul_opt.errors import InputError, NoSolutionError
from skyhaul_opt.safe_output import OutputError

FLAGS = {
    "target_lambda": "--target-lambda",
    "sync": "--sync",
    "method": "--method",
    "max_grid_points": "--max-grid-points",
    "refine": "--no-refine",
    "out": "--out",
}


@pytest.mark.parametrize(
    ("text", "shown"),
    [
        ("sync='utc' needs the start time", "--sync utc needs the start time"),
        ("use method='milp' or method='min-drone'", "use --method milp or --method min-drone"),
        ("raise it with max_grid_points", "raise it with --max-grid-points"),
        ("set refine=False", "set --no-refine"),
        ("the method and the out folder", "the method and the out folder"),  # prose stays
        ("demand_mbps=5 and other_name", "demand_mbps=5 and other_name"),  # not a parameter
    ],
)
def test_parameter_names_in_the_text_become_flags(text, shown):
    """``name=value`` and underscored names of known parameters are written as flags."""
    assert in_flags(text, FLAGS) == shown


def test_the_path_of_an_argument_error_becomes_its_flag():
    """``<argument>: target_lambda: ...`` is shown as ``<argument>: --target-lambda: ...``."""
    error = InputError("<argument>", "target_lambda", "must lie in [0, 1], got 2")
    assert cli_message(error, FLAGS) == "<argument>: --target-lambda: must lie in [0, 1], got 2"


def test_a_file_error_keeps_its_field_path():
    """A field inside a file is not a parameter, even when a flag has its name."""
    error = InputError("inst.json", "sync", "must be a string")
    assert cli_message(error, FLAGS) == "inst.json: sync: must be a string"


def test_an_output_error_names_the_flag_that_named_the_file():
    """``out /tmp/x: is a directory`` is shown as ``--out /tmp/x: ...``."""
    error = OutputError("out /tmp/x", "", "is a directory, not a file")
    assert cli_message(error, FLAGS) == "--out /tmp/x: is a directory, not a file"


def test_errors_that_are_not_input_errors_are_translated_in_their_text():
    """The text of any other error gets the same translation."""
    error = NoSolutionError("no configuration reaches lambda; lower target_lambda")
    assert cli_message(error, FLAGS) == "no configuration reaches lambda; lower --target-lambda"


def test_every_subcommand_maps_its_parameters_to_real_flags():
    """The names each subcommand declares for the library point at flags it really has."""
    parser = build_parser(["solve"])
    commands = next(a for a in parser._actions if a.dest == "command")
    checked = 0
    for name, sub in commands.choices.items():
        library = sub.get_default("library_flags") or {}
        own = set(option_flags(sub).values())
        assert set(library.values()) <= own, name
        checked += len(library)
    assert checked > 20  # solve's method parameters, export-mission's and generate's names
