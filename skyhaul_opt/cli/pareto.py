"""``skyhaul solve ... --pareto CSV``: the relays-vs-lambda curve as a CSV and a picture."""

from __future__ import annotations

import argparse
import csv
import io
from pathlib import Path

from skyhaul_opt.cli.method_flags import flag_value
from skyhaul_opt.errors import InputError
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.safe_output import atomic_write_text, check_output_target


def add_pareto_argument(parser: argparse.ArgumentParser) -> None:
    """The ``--pareto`` option of ``skyhaul solve``."""
    parser.add_argument(
        "--pareto",
        metavar="CSV",
        help="compute the best verified lambda for every relay count up to what lambda 1 needs"
        " (two-step, air-part, maxcap, lns, milp) and write it here, with a plot beside it"
        " (same name, .png); the knee is marked",
    )


def pareto_targets(args: argparse.Namespace) -> tuple[str, str]:
    """The CSV and PNG paths, refused before any work when they cannot be written."""
    from skyhaul_opt.tradeoff.pareto import PARETO_METHODS

    if args.method not in PARETO_METHODS:
        raise InputError(
            "<argument>",
            "--pareto",
            f"takes --method {', '.join(PARETO_METHODS)}, not {args.method}",
        )
    for option, value in (
        ("--output", args.output),
        ("--budget", flag_value(args, "--budget")),
        ("--target-lambda", args.target_lambda),
        ("--write-model", flag_value(args, "--write-model")),
    ):
        if value is not None:
            raise InputError("<argument>", "--pareto", f"does not combine with {option}")
    csv_path = args.pareto
    check_output_target(csv_path, "--pareto")
    path = Path(csv_path)
    if not path.name or path.suffix.lower() != ".csv":
        raise InputError(f"--pareto {csv_path}", "", "the curve is a CSV file: name it *.csv")
    png_path = str(path.with_suffix(".png"))
    check_output_target(png_path, "--pareto")
    return csv_path, png_path


def run_pareto(args: argparse.Namespace, instance: Instance, options: dict) -> int:
    """Compute the curve, write the CSV and the plot, print the table."""
    from skyhaul_opt.tradeoff.pareto import pareto_curve

    csv_path, png_path = pareto_targets(args)
    curve = pareto_curve(instance, args.method, options)  # progress: the logger
    rows = curve.rows()
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    _plot(curve, png_path)
    atomic_write_text(csv_path, buffer.getvalue())
    if not args.quiet:
        print(f"instance  {instance.name}\nmethod    {args.method} (--pareto)\n")
        print("relays allowed  relays  lambda  source")
        for k, point in enumerate(curve.points):
            mark = "  <- knee" if k == curve.knee else ""
            relays = "-" if point.relays is None else point.relays
            print(f"{point.budget:>14}  {relays:>6}  {point.lam:.4f}  {point.source}{mark}")
        print(f"\ncurve written to {csv_path} and {png_path}")
    return 0


def _plot(curve, png_path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from skyhaul_opt.plotting.save import save_figure
    from skyhaul_opt.tradeoff.plot import plot_pareto

    figure, ax = plt.subplots(figsize=(6, 4))
    try:
        plot_pareto(curve, ax=ax)
        ax.set_title(f"{curve.method}: relays vs lambda")
        save_figure(figure, png_path, format="png", option="--pareto")
    finally:
        plt.close(figure)
