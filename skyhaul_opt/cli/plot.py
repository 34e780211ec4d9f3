"""``skyhaul plot``: draw a solution on a map (PNG, SVG or PDF by the file suffix)."""

from __future__ import annotations

import argparse

from skyhaul_opt.configuration.files import read_solution
from skyhaul_opt.instance import read_instance
from skyhaul_opt.verifier import verify


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``plot`` subcommand."""
    parser = commands.add_parser("plot", help="draw a solution on a map")
    parser.add_argument("instance", help="instance file (JSON)")
    parser.add_argument("solution", help="solution or configuration file (JSON)")
    parser.add_argument("-o", "--output", required=True, help="image file, e.g. map.png")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Verify (for the link colours) and draw."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from skyhaul_opt.plotting import plot_network
    from skyhaul_opt.plotting.save import save_figure

    instance = read_instance(args.instance)
    solution = read_solution(args.solution)
    report = verify(instance, solution.configuration, target=solution.target_lambda)
    figure, ax = plt.subplots(figsize=(8, 8))
    plot_network(instance, solution.configuration, report, ax=ax)
    save_figure(figure, args.output)
    plt.close(figure)
    print(f"map written to {args.output}")
    return 0
