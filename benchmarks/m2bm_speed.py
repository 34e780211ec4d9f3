"""Benchmark: M2BM time for n = 50, 200, 1000, the paper's algorithm and the fast one side by side.

Old and new relay positions are drawn uniformly in a 3 km disc (seeded). Per size, the
benchmark times, on the same matrices in the same run:

- ``paper``: the paper's Alg. 2 step 1 (sort the edges, add them one by one, re-run networkx
  max-flow until the matching is perfect), in a child process stopped after ``--paper-limit``
  seconds; a stopped run is reported as "> limit", and its ratio as a lower bound; once it is
  stopped at some n, it is not run at larger n (it only gets slower), and those rows carry the
  same lower bounds;
- ``threshold``: the default first pass (binary search over the distinct distances, each step a
  Dinic max-flow in scipy);
- ``threshold-hk``: the same search with scipy's Hopcroft-Karp
  (``maximum_bipartite_matching``) per step, which the issue proposed, kept to show why Dinic is
  the default;
- ``second pass``: the least-total assignment at the optimal bottleneck (scipy's
  ``linear_sum_assignment``), which every method's result goes through.

Every method's bottleneck is checked against the others on the same matrix. Medians over
``--repeats`` runs (the paper's algorithm runs once per matrix). Run from the repository root::

    python benchmarks/m2bm_speed.py     # writes benchmarks/results/m2bm/
"""

from __future__ import annotations

import argparse
import multiprocessing
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from _common import median_seconds, provenance, write_csv
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import maximum_bipartite_matching

from skyhaul_opt.migration.matching import (
    bottleneck_paper,
    bottleneck_threshold,
    distances,
    min_total_at_bottleneck,
)
from skyhaul_opt.safe_output import atomic_write_text

OUT = Path(__file__).resolve().parent / "results" / "m2bm"
TARGET_N, TARGET_S = 1000, 1.0


def random_cost(n: int, seed: int) -> np.ndarray:
    """Distances between ``n`` old and ``n`` new positions uniform in a 3 km disc."""
    rng = np.random.default_rng(seed)
    radius = 1500.0 * np.sqrt(rng.random((2, n)))
    angle = 2 * np.pi * rng.random((2, n))
    points = np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=-1)
    return distances(points[0], points[1])


def threshold_hopcroft_karp(cost: np.ndarray) -> float:
    """The threshold search with scipy's Hopcroft-Karp per step; returns the bottleneck."""
    n = len(cost)
    lower = max(float(cost.min(axis=1).max()), float(cost.min(axis=0).max()))
    values = np.unique(cost[cost >= lower])
    lo, hi = 0, len(values) - 1
    while lo < hi:
        mid = (lo + hi) // 2
        graph = csr_matrix(cost <= values[mid])
        matched = maximum_bipartite_matching(graph, perm_type="column")
        if np.count_nonzero(matched >= 0) == n:
            hi = mid
        else:
            lo = mid + 1
    return float(values[lo])


def _paper_child(cost: np.ndarray, queue) -> None:
    begin = time.perf_counter()
    result = bottleneck_paper(cost)
    queue.put((time.perf_counter() - begin, result.bottleneck))


def time_paper(cost: np.ndarray, limit: float) -> tuple[float | None, float | None]:
    """(seconds, bottleneck) of the paper's algorithm, or (None, None) past ``limit``."""
    queue = multiprocessing.get_context("fork").Queue()
    child = multiprocessing.get_context("fork").Process(target=_paper_child, args=(cost, queue))
    child.start()
    child.join(limit)
    if child.is_alive():
        child.terminate()
        child.join()
        return None, None
    return queue.get()


def run(sizes, matrices, repeats, paper_limit, seed):
    """One row per (n, matrix)."""
    rows = []
    paper_stopped = False  # once the paper's algorithm is stopped at some n, larger n are skipped
    for n in sorted(sizes):
        for k in range(matrices):
            cost = random_cost(n, seed + 1000 * n + k)
            fast_s, fast = median_seconds(lambda c=cost: bottleneck_threshold(c), repeats)
            hk_s, hk = median_seconds(lambda c=cost: threshold_hopcroft_karp(c), repeats)
            second_s, second = median_seconds(
                lambda c=cost, b=fast.bottleneck: min_total_at_bottleneck(c, b), repeats
            )
            paper_s, paper = (None, None) if paper_stopped else time_paper(cost, paper_limit)
            checks = (("threshold-hk", hk), ("paper", paper), ("second pass", second.bottleneck))
            for name, value in checks:
                if value is not None and abs(value - fast.bottleneck) > 1e-9:
                    raise AssertionError(f"n={n}: {name} bottleneck {value} != {fast.bottleneck}")
            rows.append(
                (n, k, paper_s, fast_s, hk_s, second_s, fast.bottleneck, fast.total, second.total)
            )
            if paper_s is None and not paper_stopped:
                paper_stopped, shown = True, f"stopped at {paper_limit:g} s"
            elif paper_s is None:
                shown = "not run (stopped at a smaller n)"
            else:
                shown = f"{paper_s:.3f} s"
            print(
                f"n={n} #{k}: paper {shown}, threshold {fast_s:.4f} s, hopcroft-karp"
                f" {hk_s:.4f} s, second pass {second_s:.4f} s",
                flush=True,
            )
    return rows


def report(rows, args) -> str:
    """The Markdown report."""
    lines = [
        "# M2BM: the paper's algorithm and the fast threshold search",
        "",
        f"- command: `python benchmarks/m2bm_speed.py --sizes {' '.join(map(str, args.sizes))}"
        f" --matrices {args.matrices} --repeats {args.repeats} --paper-limit {args.paper_limit:g}`",
        f"- {provenance()}",
        "- matrices: distances between n old and n new positions uniform in a 3 km disc;"
        f" {args.matrices} matrices per n; medians of {args.repeats} runs per matrix (the paper's"
        " algorithm: one run), then the median over the matrices",
        "- every method's bottleneck equals the others' on every matrix (checked in the run);"
        " `> limit`: the paper's algorithm was stopped after the limit (or not run at this n"
        " because it was stopped at a smaller one), and the ratio is a lower bound",
        "",
        "| n | paper s | threshold s (default) | ratio paper / threshold | threshold with"
        " Hopcroft-Karp s (min-max) | second pass s | fast total s (both passes) |",
        "|---|---|---|---|---|---|---|",
    ]
    for n in sorted({r[0] for r in rows}):
        mine = [r for r in rows if r[0] == n]
        fast = statistics.median(r[3] for r in mine)
        hk = [r[4] for r in mine]
        second = statistics.median(r[5] for r in mine)
        total = statistics.median(r[3] + r[5] for r in mine)
        finished = [r[2] for r in mine if r[2] is not None]
        if len(finished) == len(mine):
            paper = statistics.median(finished)
            paper_cell, ratio_cell = f"{paper:.3f}", f"{paper / fast:.0f}x"
        else:
            paper_cell = f"> {args.paper_limit:g}"
            ratio_cell = f"> {args.paper_limit / fast:.0f}x"
        lines.append(
            f"| {n} | {paper_cell} | {fast:.4f} | {ratio_cell} |"
            f" {statistics.median(hk):.4f} ({min(hk):.4f}-{max(hk):.4f}) | {second:.4f} |"
            f" {total:.4f} |"
        )
    big = [r for r in rows if r[0] == TARGET_N]
    if big:
        total = statistics.median(r[3] + r[5] for r in big)
        verdict = "met" if total < TARGET_S else "NOT met"
        lines += [
            "",
            f"Target: n = {TARGET_N} in under {TARGET_S:g} s for the fast M2BM (first and second"
            f" pass): {verdict}, {total:.3f} s median.",
        ]
    lines.append("")
    return "\n".join(lines)


def main() -> int:
    """Run, print and write the report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[50, 200, 1000])
    parser.add_argument("--matrices", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--paper-limit", type=float, default=60.0)
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args()
    rows = run(args.sizes, args.matrices, args.repeats, args.paper_limit, args.seed)
    OUT.mkdir(parents=True, exist_ok=True)
    text = report(rows, args)
    atomic_write_text(OUT / "report.md", text)
    header = [
        "n",
        "matrix",
        "paper_s",
        "threshold_s",
        "threshold_hopcroft_karp_s",
        "second_pass_s",
        "bottleneck_m",
        "first_pass_total_m",
        "second_pass_total_m",
    ]
    write_csv(OUT / "results.csv", header, rows)
    print()
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
