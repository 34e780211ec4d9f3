"""``skyhaul plot``: draw a solution on a map (PNG, SVG, PDF, ... by the suffix or --format)."""

from __future__ import annotations

import argparse

from skyhaul_opt.cli.registry import COMMANDS
from skyhaul_opt.configuration.files import read_solution
from skyhaul_opt.instance import read_instance
from skyhaul_opt.verifier import verify


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``plot`` subcommand."""
    parser = commands.add_parser(
        "plot",
        help=COMMANDS["plot"],
        description="Draw a solution on a map. The image format follows the file extension"
        " (png, svg, pdf, ...) unless --format names it; -o - writes the image to standard"
        " output and needs --format.",
    )
    parser.add_argument("instance", help="instance file (JSON)")
    parser.add_argument("solution", help="solution or configuration file (JSON)")
    parser.add_argument(
        "-o", "--output", required=True, help="image file, e.g. map.png; - for standard output"
    )
    parser.add_argument("--format", help="image format, e.g. png (default: the file extension)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Check the output, verify (for the link colours) and draw."""
    from skyhaul_opt.plotting.save import check_image_target

    image_format = check_image_target(args.output, "--output", args.format, allow_stdout=True)
    instance = read_instance(args.instance)
    solution = read_solution(args.solution)
    report = verify(instance, solution.configuration, target=solution.target_lambda)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from skyhaul_opt.plotting import plot_network
    from skyhaul_opt.plotting.save import save_figure

    figure, ax = plt.subplots(figsize=(8, 8))
    try:
        plot_network(instance, solution.configuration, report, ax=ax)
        save_figure(figure, args.output, format=image_format, option="--output", allow_stdout=True)
    finally:
        plt.close(figure)
    if args.output != "-":
        print(f"map written to {args.output}")
    return 0
