"""``skyhaul schema``: print the JSON Schema of a file format."""

from __future__ import annotations

import argparse

from skyhaul_opt.cli.registry import COMMANDS
from skyhaul_opt.fileio import dumps_json


def schemas() -> dict[str, dict]:
    """JSON Schemas of the file formats, generated from their typed models."""
    from skyhaul_opt.adaptation.scenario_file import scenario_json_schema
    from skyhaul_opt.capacity.profile_file import ProfileFile
    from skyhaul_opt.configuration.files import SolutionFile
    from skyhaul_opt.instance.schema import instance_json_schema

    draft = "https://json-schema.org/draft/2020-12/schema"
    return {
        "instance": instance_json_schema(),
        "solution": {"$schema": draft, **SolutionFile.model_json_schema()},
        "profile": {"$schema": draft, **ProfileFile.model_json_schema()},
        "scenario": scenario_json_schema(),
    }


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``schema`` subcommand."""
    parser = commands.add_parser("schema", help=COMMANDS["schema"])
    parser.add_argument(
        "format",
        nargs="?",
        default="instance",
        choices=("instance", "solution", "profile", "scenario"),
        help="which format (default: instance)",
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the schema."""
    print(dumps_json(schemas()[args.format]), end="")
    return 0
