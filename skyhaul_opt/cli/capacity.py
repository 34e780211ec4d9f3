"""``skyhaul capacity``: fit a radio profile to measurements, or make sample measurements."""

from __future__ import annotations

import argparse
from pathlib import Path

from skyhaul_opt.capacity.fit import COEFFICIENTS, fit_profile
from skyhaul_opt.capacity.measurements import (
    read_measurements,
    sample_measurements,
    write_measurements,
)
from skyhaul_opt.capacity.profile import RadioProfile
from skyhaul_opt.capacity.profile_file import load_bundled_profile, read_profile, write_profile


def profile_argument(text: str) -> RadioProfile:
    """A bundled profile's name, or a profile file."""
    if text.endswith(".json") or Path(text).is_file():
        return read_profile(text)
    return load_bundled_profile(text, "<argument>", "--profile")


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``capacity`` subcommands."""
    parser = commands.add_parser("capacity", help="fit or sample the link capacity model")
    actions = parser.add_subparsers(dest="action", required=True, parser_class=type(parser))

    fit = actions.add_parser(
        "fit",
        help="fit a profile to a measurement CSV",
        description="Weighted least squares (feasible GLS) fit of the capacity model to a CSV"
        " with columns distance_m, angle_deg, throughput_mbps.",
    )
    fit.add_argument("measurements", help="measurement CSV")
    fit.add_argument("-o", "--output", required=True, help="profile file to write (JSON)")
    fit.add_argument("--plot", help="also draw the fitted surface with the data (PNG)")
    fit.add_argument("--name", help="profile name (default: the output file's stem)")
    fit.add_argument("--threshold", type=float, default=100.0, help="Mbps (default 100)")
    fit.add_argument("--cap", type=float, default=1000.0, help="Mbps (default 1000)")
    fit.set_defaults(run=run_fit)

    sample = actions.add_parser(
        "sample",
        help="write synthetic measurements from a profile",
        description="Synthetic measurements in the paper's campaign pattern (40-400 m in 40 m"
        " steps, -100..100 deg in 10 deg steps) with noise proportional to throughput.",
    )
    sample.add_argument("-o", "--output", required=True, help="CSV file to write")
    sample.add_argument("--profile", default="wap60g-paper", help="bundled name or file")
    sample.add_argument("--seed", type=int, default=0)
    sample.add_argument("--noise", type=float, default=0.05, help="relative std (default 0.05)")
    sample.add_argument("--samples-per-cell", type=int, default=20)
    sample.set_defaults(run=run_sample)


def run_fit(args: argparse.Namespace) -> int:
    """Fit, report, write the profile (and the plot)."""
    data = read_measurements(args.measurements)
    name = args.name or Path(args.output).stem
    source = Path(args.measurements).name
    result = fit_profile(data, name=name, threshold=args.threshold, cap=args.cap, source=source)
    profile = result.profile
    write_profile(profile, args.output, fit=result.statistics())
    print(
        f"fitted {name} to {result.rows_used} samples (left out: {result.rows_without_link}"
        f" without a link, {result.rows_censored} at or near the cap)"
    )
    for key in COEFFICIENTS:
        print(f"  {key} = {getattr(profile, key):+.6e}")
    print(f"R^2 {result.r2:.4f} (weighted {result.r2_weighted:.4f})")
    print(
        f"residual std {result.residual_std:.1f} Mbps, relative {result.relative_residual_std:.1%};"
        f" variance ~ fitted^{result.variance_power:.2f}"
    )
    print(
        f"aligned range at {profile.threshold:g} Mbps: {profile.max_range(profile.threshold):.1f} m"
    )
    print(f"profile written to {args.output}")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from skyhaul_opt.plotting import plot_capacity_surface
        from skyhaul_opt.plotting.save import save_figure

        ax = plot_capacity_surface(profile, data)
        save_figure(ax.figure, args.plot)
        plt.close(ax.figure)
        print(f"surface plot written to {args.plot}")
    return 0


def run_sample(args: argparse.Namespace) -> int:
    """Write synthetic measurements."""
    profile = profile_argument(args.profile)
    data = sample_measurements(
        profile, seed=args.seed, noise=args.noise, samples_per_cell=args.samples_per_cell
    )
    write_measurements(data, args.output)
    print(f"{len(data)} samples from {profile.name} (seed {args.seed}) written to {args.output}")
    return 0
