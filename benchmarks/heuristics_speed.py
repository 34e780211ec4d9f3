"""Benchmark: solve time of two-step and the baselines by instance size, and its growth.

Instances follow the paper's large-scale simulation: applications scattered in a 900 m disc
around the GS, demands uniform in 100-1000 Mbps, 3-radio relays, and a GS with unlimited radios
(a second series gives the GS three radios, so that sessions share GS sectors, with demands of
10-60 Mbps so that three radios can carry them). For each size
(5, 10, 20, 40 applications) and method, the median wall time over the instances is reported,
with the median relays; infeasible draws (a method finds no configuration) are counted, not
timed. The growth of two-step's time is fitted against applications, sessions per GS sector
and relays per sector, to set against the paper's ``O(M (K^3 + N^3))``.

Run from the repository root::

    python benchmarks/heuristics_speed.py        # writes benchmarks/results/heuristics/

Options: ``--instances N`` per size (default 10), ``--sizes 5 10 20 40``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from _common import provenance, write_csv

from skyhaul_opt.errors import NoSolutionError
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.instance.random_instances import random_document
from skyhaul_opt.methods import get_method
from skyhaul_opt.safe_output import atomic_write_text
from skyhaul_opt.verifier import verify

OUT = Path(__file__).resolve().parent / "results" / "heuristics"
METHODS = ("two-step", "air-part", "maxcap", "steiner-mst", "min-drone")


def run(sizes, count, gs_radios, seed, demand):
    """Rows of (series, size, instance, method, seconds, relays, feasible, K, N)."""
    rows = []
    for size in sizes:
        rng = np.random.default_rng(seed + size)
        for k in range(count):
            document = random_document(
                rng, f"n{size}-{k}", size, 900.0, gs_radios=gs_radios, demand_mbps=demand
            )
            instance = instance_from_document(document)
            for name in METHODS:
                method = get_method(name)
                target = 0.0 if method.maximizes_lambda({}) else 1.0
                begin = time.perf_counter()
                try:
                    out = method.run(instance, target)
                except NoSolutionError:
                    rows.append((str(gs_radios), size, k, name, None, None, False, None, None))
                    continue
                seconds = time.perf_counter() - begin
                report = verify(instance, out.configuration, target=target, fairness=False)
                sectors = len({v for v in _sectors(instance, out).values()}) or 1
                rows.append(
                    (
                        str(gs_radios),
                        size,
                        k,
                        name,
                        seconds,
                        out.configuration.relay_count,
                        report.feasible,
                        len(instance.sessions) / sectors,
                        out.statistics.get("radial_relays", out.configuration.relay_count)
                        / sectors,
                    )
                )
            print(f"gs {gs_radios}, {size} apps, instance {k}: done", flush=True)
    return rows


def _sectors(instance, out):
    from skyhaul_opt.heuristics.radial import sectors_at

    return sectors_at(instance, out.configuration.ground_station.yaw)


def _slope(x, y) -> float:
    x, y = np.log(np.asarray(x, float)), np.log(np.asarray(y, float))
    return float(np.polyfit(x, y, 1)[0])


def report(rows, args) -> str:
    """The Markdown report."""
    lines = [
        "# Two-step and baselines: solve time by instance size",
        "",
        f"- command: `python benchmarks/heuristics_speed.py --instances {args.instances}"
        f" --sizes {' '.join(map(str, args.sizes))}`",
        f"- {provenance()}",
        "- instances: applications scattered in a 900 m disc, 3-radio relays; series `unlimited`"
        " (the paper's GS, 100-1000 Mbps) and `3` (a GS with three radios, 10-60 Mbps so that"
        " its sectors can carry every session)",
        "- time: wall time of the method alone (the verifier run afterwards is not counted);"
        " median over the instances where the method found a configuration",
        "",
    ]
    for series in sorted({r[0] for r in rows}):
        lines += [
            f"## GS radios: {series}",
            "",
            "| apps | " + " | ".join(f"{m} s (relays)" for m in METHODS) + " |",
            "|---|" + "---|" * len(METHODS),
        ]
        for size in sorted({r[1] for r in rows if r[0] == series}):
            cells = []
            for m in METHODS:
                done = [
                    r
                    for r in rows
                    if r[0] == series and r[1] == size and r[3] == m and r[4] is not None
                ]
                failed = sum(
                    1
                    for r in rows
                    if r[0] == series and r[1] == size and r[3] == m and r[4] is None
                )
                if not done:
                    cells.append(f"- ({failed} infeasible)")
                    continue
                cell = (
                    f"{statistics.median(r[4] for r in done):.3f}"
                    f" ({statistics.median(r[5] for r in done):g})"
                )
                if failed:
                    cell += f", {failed} infeasible"
                cells.append(cell)
            lines.append(f"| {size} | " + " | ".join(cells) + " |")
        two = [r for r in rows if r[0] == series and r[3] == "two-step" and r[4] is not None]
        if len({r[1] for r in two}) >= 2:
            by_size = sorted({r[1] for r in two})
            medians = [statistics.median(r[4] for r in two if r[1] == s) for s in by_size]
            per_k = [statistics.median(r[7] for r in two if r[1] == s) for s in by_size]
            per_n = [statistics.median(r[8] for r in two if r[1] == s) for s in by_size]
            lines += [
                "",
                f"two-step time grows as apps^{_slope(by_size, medians):.2f};"
                f" sessions per GS sector K = {', '.join(f'{v:.1f}' for v in per_k)} and"
                f" radial relays per sector N = {', '.join(f'{v:.1f}' for v in per_n)}"
                f" give time ~ K^{_slope(per_k, medians):.2f} ~ N^{_slope(per_n, medians):.2f}"
                " (the paper bounds it by O(M (K^3 + N^3))).",
            ]
        lines.append("")
    return "\n".join(lines)


def main() -> int:
    """Run both series, print and write the report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instances", type=int, default=10)
    parser.add_argument("--sizes", type=int, nargs="+", default=[5, 10, 20, 40])
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    rows = run(args.sizes, args.instances, "unlimited", args.seed, (100.0, 1000.0))
    # three GS radios must carry every session: lighter demands keep the sectors feasible
    rows += run(args.sizes, args.instances, 3, args.seed, (10.0, 60.0))
    OUT.mkdir(parents=True, exist_ok=True)
    text = report(rows, args)
    atomic_write_text(OUT / "report.md", text)
    header = [
        "gs_radios",
        "apps",
        "instance",
        "method",
        "seconds",
        "relays",
        "feasible",
        "sessions_per_sector",
        "radial_relays_per_sector",
    ]
    write_csv(OUT / "results.csv", header, rows)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
