"""Solve the paper's exp1-far with two-step and lns, print both summaries, save both maps.

Run from the repository root::

    python examples/solve_and_plot.py --out /tmp/skyhaul-example

Two-step (the paper's method) keeps hops of one length per chain; lns (beyond the paper) sizes
each hop to the radios at its ends, and needs fewer relays on this instance.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import skyhaul_opt as sk


def main(out: Path) -> None:
    """Solve, print, plot into ``out``."""
    inst = sk.read_instance("instances/paper/exp1-far.json")
    figure, axes = plt.subplots(1, 2, figsize=(12, 6))
    for ax, method in zip(axes, ("two-step", "lns"), strict=True):
        res = sk.solve(inst, method)
        print(res.summary(), end="\n\n")
        res.plot(ax=ax)
        ax.set_title(f"{method}: {res.relays} relays, lambda {res.lam:.3f} ({res.status.value})")
    out.mkdir(parents=True, exist_ok=True)
    figure.savefig(out / "exp1-far.png", dpi=100)
    plt.close(figure)
    print(f"maps written to {out / 'exp1-far.png'}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("example-output"))
    main(parser.parse_args().out)
