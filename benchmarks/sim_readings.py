"""Report: the paper's simulation claims under the four GS readings of the paradise suites.

The paper's GS has "enough radio capacity"; the suites ``paradise`` (unlimited GS),
``paradise-enough`` (M = ceil(total demand / 1000 Mbps) radios), ``paradise-enough1`` (M + 1)
and ``paradise-enough2`` (M + 2) read that four ways, with the same draws. This script runs
nothing: it reads the ``sim.csv`` of each of them that exists under the results folder (written
by ``skyhaul bench sim SUITE``) and writes ``sim_readings.md``: one table per claim of the
paper (section "Large Scale Simulations") with a column per reading, our figure and its n;
then, per reading, the instances where lambda = 1 is proven unreachable or was not found, and
how many instances each method brought to lambda = 1. It names the folders it read, with the
command and provenance their reports record, and the ones that are missing. The figures are
those of :mod:`skyhaul_opt.benchmarking.sim_report` (the logic is in
:mod:`skyhaul_opt.benchmarking.sim_readings`).

Run from the repository root::

    python benchmarks/sim_readings.py        # writes benchmarks/results/sim_readings.md

Options: ``--results DIR`` (where the suites' results folders are, default
benchmarks/results/), ``--out DIR`` (default benchmarks/results/).
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from _common import provenance

from skyhaul_opt.benchmarking.sim_readings import write_sim_readings

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"


def _command(argv: list[str]) -> str:
    return shlex.join(["python", "benchmarks/sim_readings.py", *argv])


def main(argv: list[str] | None = None) -> int:
    """Read the four suites' results and write the report."""
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", type=Path, default=RESULTS, help="the suites' results")
    parser.add_argument("--out", type=Path, default=RESULTS, help="where the report goes")
    args = parser.parse_args(argv)
    path = write_sim_readings(
        args.results, args.out, _command(argv), provenance(), ROOT / "instances", ROOT
    )
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
