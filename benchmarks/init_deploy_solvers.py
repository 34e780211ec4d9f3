"""Benchmark: Init_Deploy's two solvers side by side (``init_deploy=multiplier|convex``).

The radial methods size each GS sector's chains with Init_Deploy's convex relaxation
(DESIGN §5). ``multiplier`` (the default) solves it exactly by a 1-D search on the Lagrange
multiplier; ``convex`` hands the same program to cvxpy + Clarabel. This script runs two-step,
air-part and maxcap with both on the paper's instances and a suite (default ``small``), in one
run, and reports per method how often the verified relay counts agree, the wall time of both
(total and ratio) and the time per relaxation solved.

Run from the repository root::

    python benchmarks/init_deploy_solvers.py            # writes benchmarks/results/init_deploy/
    python benchmarks/init_deploy_solvers.py --suite medium --out /tmp/init_deploy
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

from _common import provenance, write_csv

from skyhaul_opt import solve
from skyhaul_opt.errors import SkyhaulError
from skyhaul_opt.formulations.init_deploy_cvx import relax_cvx
from skyhaul_opt.heuristics.init_deploy import relax, relaxation_solver
from skyhaul_opt.instance import read_instance
from skyhaul_opt.safe_output import atomic_write_text
from skyhaul_opt.suites import read_suite

ROOT = Path(__file__).resolve().parents[1]
METHODS = ("two-step", "air-part", "maxcap")
SOLVERS = {"multiplier": relax, "convex": relax_cvx}
HEADER = ["method", "instance", "solver", "relays", "lambda", "seconds", "relaxations"]


def run_one(instance, method: str, solver: str) -> tuple:
    """Relays, lambda, seconds and relaxations solved of one run (relays None: no result)."""
    calls = [0]

    def counted(hops, shortest, margin):
        calls[0] += 1
        return SOLVERS[solver](hops, shortest, margin)

    begin = time.perf_counter()
    try:
        # the registry's parameter, with a counting wrapper around the same solver inside
        with relaxation_solver(counted):
            result = solve(instance, method, init_deploy="multiplier")
    except SkyhaulError:
        result = None
    seconds = time.perf_counter() - begin
    if result is None or not result.feasible:
        return None, None, seconds, calls[0]
    return result.relays, result.lam, seconds, calls[0]


def _report(rows: list[list], command: str) -> str:
    lines = [
        "# Init_Deploy's solvers: the multiplier search against cvxpy + Clarabel",
        "",
        f"- command: `{command}`",
        f"- {provenance()}",
        "- relays compared on the instances where both solvers give a verified configuration",
        "",
        "| method | instances | same relays | convex fewer | convex more | multiplier s |"
        " convex s | convex / multiplier | ms per relaxation (multiplier, convex) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for method in METHODS:
        mine = {(r[1], r[2]): r for r in rows if r[0] == method}
        names = sorted({r[1] for r in rows if r[0] == method})
        both = [n for n in names if None not in (mine[n, "multiplier"][3], mine[n, "convex"][3])]
        same = sum(mine[n, "multiplier"][3] == mine[n, "convex"][3] for n in both)
        fewer = sum(mine[n, "convex"][3] < mine[n, "multiplier"][3] for n in both)
        more = len(both) - same - fewer
        seconds = {s: sum(mine[n, s][5] for n in names) for s in SOLVERS}
        per_call = {}
        for s in SOLVERS:
            times = [mine[n, s][5] / mine[n, s][6] for n in names if mine[n, s][6]]
            per_call[s] = 1000 * statistics.median(times) if times else float("nan")
        lines.append(
            f"| {method} | {len(names)} | {same}/{len(both)} | {fewer} | {more} |"
            f" {seconds['multiplier']:.1f} | {seconds['convex']:.1f} |"
            f" {seconds['convex'] / seconds['multiplier']:.1f}x |"
            f" {per_call['multiplier']:.1f}, {per_call['convex']:.1f} |"
        )
    lines += [
        "",
        "The time per relaxation is the run's wall time over the relaxations it solved (median",
        "over instances), so it includes the rest of the method: it bounds the solver's own",
        "cost from above.",
        "",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run both solvers on the paper's instances and the suite, print and write the report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="small", help="suite under instances/ (default small)")
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/init_deploy")
    args = parser.parse_args(argv)
    _, paths = read_suite(ROOT / "instances" / args.suite)
    paths = sorted((ROOT / "instances" / "paper").glob("*.json")) + list(paths)
    rows = []
    for method in METHODS:
        for path in paths:
            instance = read_instance(path)
            for solver in SOLVERS:
                relays, lam, seconds, calls = run_one(instance, method, solver)
                rows.append([method, path.stem, solver, relays, lam, round(seconds, 4), calls])
        print(f"{method}: {len(paths)} instances done", flush=True)
    command = "python benchmarks/init_deploy_solvers.py" + (
        f" --suite {args.suite}" if args.suite != "small" else ""
    )
    text = _report(rows, command)
    print(text)
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out / "report.md", text)
    write_csv(args.out / "results.csv", HEADER, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
