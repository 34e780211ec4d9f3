"""Benchmark: relays of ``lns`` against two-step on the committed suites, side by side.

For every sampled instance both methods run through :func:`skyhaul_opt.solve.solve` (so both
configurations are verified) at target ``lambda = 1``; where two-step does not reach it, both
are compared at what they reach (``lns`` improves two-step's best configuration at the level
two-step reached, so the two are compared at the same level). Each row records relays, the
level, wall time and the chain lower bound (``skyhaul_opt.bounds.chain_lower_bound``, a proven
floor at ``lambda = 1``); on ``small`` also the MILP's proven optimum from the committed gap
results.

Run from the repository root::

    python benchmarks/lns_gains.py --jobs 2     # writes benchmarks/results/lns/

Options: ``--per-size N`` instances per application count and suite (default 10, spread
evenly over the suite's files), ``--suites small medium paradise paradise-enough
paradise-enough1``,
``--jobs J`` (default 2), ``--out DIR``.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import sys
import time
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from _common import provenance, write_csv

from skyhaul_opt.bounds import chain_lower_bound
from skyhaul_opt.errors import NoSolutionError, TargetNotMetError
from skyhaul_opt.instance import read_instance
from skyhaul_opt.safe_output import atomic_write_text
from skyhaul_opt.solve import solve

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "lns"
SUITES = ("small", "medium", "paradise", "paradise-enough", "paradise-enough1")
METHODS = ("two-step", "lns")
HEADER = [
    "suite",
    "instance",
    "apps",
    "method",
    "relays",
    "level",
    "target_met",
    "seconds",
    "chain_bound",
    "milp_optimum",
]


def _sample(suite: str, per_size: int) -> list[Path]:
    """Up to ``per_size`` files per application count, spread evenly over the sorted files."""
    by_apps: dict[int, list[Path]] = defaultdict(list)
    for path in sorted((ROOT / "instances" / suite).glob(f"{suite}-*.json")):
        by_apps[len(read_instance(path).applications)].append(path)
    chosen = []
    for apps in sorted(by_apps):
        files = by_apps[apps]
        step = max(1, len(files) // per_size)
        chosen += files[::step][:per_size]
    return chosen


def _milp_optima() -> dict[str, int]:
    path = ROOT / "benchmarks" / "results" / "small" / "gap.csv"
    with path.open() as handle:
        return {
            r["instance"]: int(r["milp_relays"])
            for r in csv.DictReader(handle)
            if r["method"] == "two-step" and r["milp_status"] == "optimal"
        }


def _run(task: tuple[str, str]) -> list[list]:
    suite, file = task
    instance = read_instance(file)
    bound = chain_lower_bound(instance)
    rows = []
    for method in METHODS:
        begin = time.perf_counter()
        try:
            solution, _ = solve(instance, method, 1.0)
            relays, level, met = solution.configuration.relay_count, 1.0, True
        except TargetNotMetError as error:
            output = error.output
            relays = output.configuration.relay_count
            level, met = float(output.statistics["reached_target"]), False
        except NoSolutionError:
            relays, level, met = None, 0.0, False
        seconds = time.perf_counter() - begin
        rows.append(
            [suite, instance.name, len(instance.applications), method, relays, level, met,
             round(seconds, 3), bound, None]
        )  # fmt: skip
    return rows


def _pair(rows, suite, apps=None):
    """(two-step, lns) relay pairs on instances where both have a configuration."""
    by = defaultdict(dict)
    for r in rows:
        if r[0] == suite and (apps is None or r[2] == apps) and r[4] is not None:
            by[r[1]][r[3]] = r
    return [(v["two-step"], v["lns"]) for v in by.values() if len(v) == 2]


def report(rows, args, elapsed) -> str:
    """The markdown report."""
    lines = [
        "# lns against two-step",
        "",
        f"- command: `python benchmarks/lns_gains.py --per-size {args.per_size} --jobs"
        f" {args.jobs}`",
        f"- {provenance()}; wall time {elapsed:.0f} s",
        "- both methods through `skyhaul_opt.solve.solve` (every configuration verified) at"
        " target lambda 1; where two-step does not reach it, lns improves two-step's best"
        " configuration at the level two-step reached and the two are compared there",
        "- lns: default time limit 25 s per instance, counted from the start (the seeds, two-step"
        " and Air-Part, always finish)",
        "",
        "| suite | apps | instances | both at lambda 1 | two-step relays | lns relays | fewer |"
        " below lambda 1: two-step / lns relays | lns more on any instance |"
        " lns median s (max) | two-step median s | chain bound (sum) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for suite in args.suites:
        sizes = sorted({r[2] for r in rows if r[0] == suite})
        for apps in sizes:
            pairs = _pair(rows, suite, apps)
            met = [(a, b) for a, b in pairs if a[6] and b[6]]
            below = [(a, b) for a, b in pairs if not a[6]]
            two = sum(a[4] for a, _ in met)
            new = sum(b[4] for _, b in met)
            fewer = f"{100 * (1 - new / two):.1f} %" if two else "-"
            below_cell = (
                f"{sum(a[4] for a, _ in below)} / {sum(b[4] for _, b in below)} ({len(below)})"
                if below
                else "-"
            )
            worse = sum(1 for a, b in pairs if b[4] > a[4] and a[5] == b[5])
            times = [b[7] for _, b in pairs]
            base = [a[7] for a, _ in pairs]
            bound = sum(a[8] for a, _ in met if a[8] is not None)
            lines.append(
                f"| {suite} | {apps} | {len(pairs)} | {len(met)} | {two} | {new} | {fewer} |"
                f" {below_cell} | {worse} | {statistics.median(times):.1f} ({max(times):.1f}) |"
                f" {statistics.median(base):.1f} | {bound} |"
            )
    optima = [r for r in rows if r[3] == "lns" and r[9] is not None]
    if optima:
        hit = sum(1 for r in optima if r[4] == r[9])
        lines += [
            "",
            f"On `small`, lns equals the MILP's proven optimum on {hit} of the {len(optima)}"
            " instances where the MILP proved optimality (committed"
            " `benchmarks/results/small/gap.csv`).",
        ]
    lines += [
        "",
        "The chain bound is `max_k ceil(r_k / max_range(T_k)) - 1` summed over the instances"
        " where both reach lambda 1: a proven floor, weak on multi-application instances (it"
        " counts one chain); the gap of lns to it is an upper bound on lns's true gap.",
        "",
    ]
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-size", type=int, default=10)
    parser.add_argument("--suites", nargs="+", default=list(SUITES), choices=SUITES)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    tasks = [(s, str(f)) for s in args.suites for f in _sample(s, args.per_size)]
    optima = _milp_optima()
    begin = time.perf_counter()
    rows = []
    with ProcessPoolExecutor(args.jobs) as pool:
        for k, found in enumerate(pool.map(_run, tasks), start=1):
            for row in found:
                if row[0] == "small":
                    row[9] = optima.get(row[1])
            rows += found
            print(f"{k}/{len(tasks)}: {found[0][0]} {found[0][1]}: two-step {found[0][4]},"
                  f" lns {found[1][4]}", flush=True)  # fmt: skip
    elapsed = time.perf_counter() - begin
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv(args.out / "results.csv", HEADER, rows)
    atomic_write_text(args.out / "report.md", report(rows, args, elapsed))
    print(f"wrote {args.out / 'report.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
