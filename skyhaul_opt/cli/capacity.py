"""``skyhaul capacity``: fit a radio profile to measurements, or make sample measurements.

Every option is range-checked at parse time and every output target before any work, so a
refused ``--plot`` never leaves a profile written without it; ``-o -`` writes the profile or
the CSV to standard output (the report then goes to standard error).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import TextIO

from skyhaul_opt.capacity.fit import COEFFICIENTS, FitResult, fit_profile
from skyhaul_opt.capacity.measurements import (
    MAX_NOISE,
    MAX_SAMPLES_PER_CELL,
    Measurements,
    read_measurements,
    sample_measurements,
    write_measurements,
)
from skyhaul_opt.capacity.profile import MAX_CAP_MBPS, RadioProfile
from skyhaul_opt.capacity.profile_file import (
    bundled_profile_names,
    load_bundled_profile,
    profile_text,
    read_profile,
)
from skyhaul_opt.cli.arguments import SEED, integer, real
from skyhaul_opt.cli.registry import COMMANDS
from skyhaul_opt.errors import InputError
from skyhaul_opt.safe_output import STDOUT, atomic_path, atomic_write_text, check_output_target

MAX_NAME_LENGTH = 100


def profile_argument(text: str) -> RadioProfile:
    """A bundled profile's name, or a profile file.

    A text that names an existing file, ends with ``.json`` or contains a path separator is a
    file; otherwise a bundled name, unless only a path of that name exists (a directory is
    then reported as one, not as an unknown profile).
    """
    path = Path(text)
    looks_like_a_file = text.endswith(".json") or os.sep in text or path.is_file()
    if looks_like_a_file or (text not in bundled_profile_names() and path.exists()):
        return read_profile(text)
    return load_bundled_profile(text, "<argument>", "--profile")


def profile_name(text: str) -> str:
    """An argparse type for a profile name: not blank, at most 100 characters, one line."""
    if not text.strip():
        raise argparse.ArgumentTypeError("must not be empty or blank")
    if len(text) > MAX_NAME_LENGTH:
        raise argparse.ArgumentTypeError(f"must be at most {MAX_NAME_LENGTH} characters")
    if not text.isprintable():
        raise argparse.ArgumentTypeError("must be printable text on one line")
    return text


profile_name.__name__ = "name"

MBPS = real(above=0.0, maximum=MAX_CAP_MBPS)


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``capacity`` subcommands."""
    parser = commands.add_parser("capacity", help=COMMANDS["capacity"])
    actions = parser.add_subparsers(dest="action", required=True, parser_class=type(parser))

    fit = actions.add_parser(
        "fit",
        help="fit a profile to a measurement CSV",
        description="Weighted least squares (feasible GLS) fit of the capacity model to a CSV"
        " with columns distance_m, angle_deg, throughput_mbps.",
    )
    fit.add_argument("measurements", help="measurement CSV")
    fit.add_argument(
        "-o", "--output", required=True, help="profile file to write (JSON); - for stdout"
    )
    fit.add_argument(
        "--plot", help="also draw the fitted surface with the data (png, svg, pdf, ...)"
    )
    fit.add_argument(
        "--name", type=profile_name, help="profile name (default: the output file's stem)"
    )
    fit.add_argument(
        "--threshold", type=MBPS, default=100.0, help="Mbps, > 0 and < --cap (default 100)"
    )
    fit.add_argument(
        "--cap",
        type=MBPS,
        default=1000.0,
        help=f"Mbps, above --threshold and <= {MAX_CAP_MBPS:g} (default 1000)",
    )
    fit.set_defaults(run=run_fit)

    sample = actions.add_parser(
        "sample",
        help="write synthetic measurements from a profile",
        description="Synthetic measurements in the paper's campaign pattern (40-400 m in 40 m"
        " steps, -100..100 deg in 10 deg steps) with noise proportional to throughput.",
    )
    sample.add_argument("-o", "--output", required=True, help="CSV file to write; - for stdout")
    sample.add_argument("--profile", default="wap60g-paper", help="bundled name or file")
    sample.add_argument("--seed", type=SEED, default=0, help="0 .. 2^32-1 (default 0)")
    sample.add_argument(
        "--noise",
        type=real(0.0, below=MAX_NOISE),
        default=0.05,
        help=f"relative std, in [0, {MAX_NOISE:g}) (default 0.05)",
    )
    sample.add_argument(
        "--samples-per-cell",
        type=integer(1, MAX_SAMPLES_PER_CELL),
        default=20,
        help=f"1 .. {MAX_SAMPLES_PER_CELL} (default 20)",
    )
    sample.set_defaults(run=run_sample)


def _check_fit_outputs(args: argparse.Namespace) -> str | None:
    """Check -o and --plot before any work; return the plot's image format."""
    if not args.threshold < args.cap:
        problem = f"must be above --threshold ({args.threshold:g}), got {args.cap:g}"
        raise InputError("<argument>", "--cap", problem)
    profile_target = check_output_target(args.output, "--output", allow_stdout=True)
    if not args.plot:
        return None
    from skyhaul_opt.plotting.save import check_image_target

    image_format = check_image_target(args.plot, "--plot")
    if profile_target is not None and Path(os.path.realpath(args.plot)) == profile_target:
        raise InputError("<argument>", "--plot", "names the same file as --output")
    return image_format


def _report(result: FitResult, name: str, out: TextIO) -> None:
    profile = result.profile
    print(
        f"fitted {name} to {result.rows_used} samples (left out: {result.rows_without_link}"
        f" without a link, {result.rows_censored} at or near the cap)",
        file=out,
    )
    for key in COEFFICIENTS:
        print(f"  {key} = {getattr(profile, key):+.6e}", file=out)
    print(f"R^2 {result.r2:.4f} (weighted {result.r2_weighted:.4f})", file=out)
    print(
        f"residual std {result.residual_std:.1f} Mbps, relative {result.relative_residual_std:.1%};"
        f" variance ~ fitted^{result.variance_power:.2f}",
        file=out,
    )
    reach = profile.max_range(profile.threshold)
    print(f"aligned range at {profile.threshold:g} Mbps: {reach:.1f} m", file=out)


def _write_fit(
    args: argparse.Namespace, text: str, data: Measurements, result: FitResult, fmt: str | None
) -> None:
    """Write the profile and the plot: both or neither (the plot first with -o -)."""
    if not args.plot:
        atomic_write_text(args.output, text, option="--output", allow_stdout=True)
        return
    assert fmt is not None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from skyhaul_opt.plotting import plot_capacity_surface
    from skyhaul_opt.plotting.save import render_figure, save_figure

    figure = plot_capacity_surface(result.profile, data).figure
    try:
        if args.output == STDOUT:
            save_figure(figure, args.plot, format=fmt, option="--plot")
            atomic_write_text(args.output, text, option="--output", allow_stdout=True)
            return
        with (
            atomic_path(args.output, option="--output") as profile_temporary,
            atomic_path(args.plot, option="--plot") as plot_temporary,
        ):
            profile_temporary.write_text(text, encoding="utf-8", newline="\n")
            render_figure(figure, plot_temporary, fmt)
    finally:
        plt.close(figure)


def run_fit(args: argparse.Namespace) -> int:
    """Check the outputs, fit, write the profile (and the plot), report."""
    image_format = _check_fit_outputs(args)
    data = read_measurements(args.measurements)
    name = args.name or (Path(args.output).stem if args.output != STDOUT else "fitted")
    source = Path(args.measurements).name
    result = fit_profile(data, name=name, threshold=args.threshold, cap=args.cap, source=source)
    text = profile_text(result.profile, fit=result.statistics())
    _write_fit(args, text, data, result, image_format)
    out = sys.stderr if args.output == STDOUT else sys.stdout
    _report(result, name, out)
    if args.output != STDOUT:
        print(f"profile written to {args.output}", file=out)
    if args.plot:
        print(f"surface plot written to {args.plot}", file=out)
    return 0


def run_sample(args: argparse.Namespace) -> int:
    """Write synthetic measurements."""
    check_output_target(args.output, "--output", allow_stdout=True)
    profile = profile_argument(args.profile)
    data = sample_measurements(
        profile, seed=args.seed, noise=args.noise, samples_per_cell=args.samples_per_cell
    )
    write_measurements(data, args.output, option="--output", allow_stdout=True)
    where = "standard output" if args.output == STDOUT else args.output
    out = sys.stderr if args.output == STDOUT else sys.stdout
    print(
        f"{len(data)} samples from {profile.name} (seed {args.seed}) written to {where}", file=out
    )
    return 0
