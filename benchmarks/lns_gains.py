"""Benchmark: relays of ``lns`` against two-step on the committed suites, side by side.

For every sampled instance both methods run through :func:`skyhaul_opt.solve` (so both
configurations are verified) at target ``lambda = 1``; where two-step does not reach it, both
are compared at what they reach (``lns`` improves two-step's best configuration at the level
two-step reached, so the two are compared at the same level). Each row records relays, the
level, wall time and the chain lower bound (``skyhaul_opt.bounds.chain_lower_bound``, a proven
floor at ``lambda = 1``); on ``small`` also the MILP's proven optimum from the committed gap
results.

Run from the repository root::

    python benchmarks/lns_gains.py --jobs 2     # writes benchmarks/results/lns/

Options: ``--per-size N`` instances per application count and suite (default 10, spread
evenly over the suite's files; 0: every instance), ``--suites small medium paradise
paradise-enough paradise-enough1 paradise-enough2``, ``--jobs J`` (default 2), ``--out DIR``.

``--two-step committed`` runs only lns and takes two-step's rows (relays, level, seconds) from
the suite's committed ``skyhaul bench sim`` results (``benchmarks/results/<suite>/sim.csv``):
two-step is deterministic, and lns computes two-step's configuration as its seed, so every lns
row also records its seed's relays and level, and the report counts on how many instances the
seed equals the committed two-step row (any difference is reported, not hidden). This is how
the full suites are run (about 25 s per instance instead of 40 s)::

    python benchmarks/lns_gains.py --per-size 0 --suites paradise-enough --two-step committed \
        --out benchmarks/results/lns/paradise-enough

The results are appended to ``OUT/results.partial.csv`` as each instance finishes; the same
command resumes an interrupted run (skipping the instances there), and the complete run
replaces ``OUT/results.csv`` and ``OUT/report.md``.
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

from skyhaul_opt import solve
from skyhaul_opt.bounds import chain_lower_bound
from skyhaul_opt.instance import read_instance
from skyhaul_opt.safe_output import atomic_write_text

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "lns"
SUITES = (
    "small",
    "medium",
    "paradise",
    "paradise-enough",
    "paradise-enough1",
    "paradise-enough2",
)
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
    "seed_relays",
    "seed_level",
]


def _sample(suite: str, per_size: int) -> list[Path]:
    """Up to ``per_size`` files per application count (0: all), spread evenly over the files."""
    by_apps: dict[int, list[Path]] = defaultdict(list)
    for path in sorted((ROOT / "instances" / suite).glob(f"{suite}-*.json")):
        by_apps[len(read_instance(path).applications)].append(path)
    chosen = []
    for apps in sorted(by_apps):
        files = by_apps[apps]
        if per_size == 0:
            chosen += files
            continue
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


def _committed_two_step(suite: str) -> dict[str, tuple[int | None, bool, float | None]]:
    """Two-step's relays, target met and seconds per instance of the suite's sim run."""
    folder = ROOT / "benchmarks" / "results" / suite
    if not (folder / "sim.csv").is_file():
        raise SystemExit(
            f"lns_gains: --two-step committed: no committed sim results {folder / 'sim.csv'}"
            " (run skyhaul bench sim on the suite, or use --two-step run)"
        )
    with (folder / "sim_times.csv").open() as handle:
        seconds = {
            r["task"].removesuffix(".json"): float(r["seconds"])
            for r in csv.DictReader(handle)
            if r["method"] == "two-step"
        }
    with (folder / "sim.csv").open() as handle:
        return {
            r["instance"]: (
                int(r["relays"]) if r["relays"] else None,
                r["status"] == "ok",
                seconds.get(r["instance"]),
            )
            for r in csv.DictReader(handle)
            if r["method"] == "two-step"
        }


def _run_method(instance, method: str) -> tuple[int | None, float, bool, float, dict]:
    """Relays, level, target met, seconds and statistics of one verified solve."""
    begin = time.perf_counter()
    result = solve(instance, method, 1.0)
    seconds = time.perf_counter() - begin
    if result.solution is None:
        return None, 0.0, False, seconds, {}
    statistics = result.solution.statistics
    # below the target, the configuration is built for the level reached
    level = 1.0 if result.feasible else float(statistics["reached_target"])
    return result.relays, level, result.feasible, seconds, statistics


def _run(task: tuple[str, str, str]) -> list[list]:
    """The rows of one instance: both methods, or only lns (``committed``: two-step later)."""
    suite, file, two_step = task
    instance = read_instance(file)
    bound = chain_lower_bound(instance)
    rows = []
    for method in METHODS if two_step == "run" else ("lns",):
        relays, level, met, seconds, statistics = _run_method(instance, method)
        seed = (statistics.get("two_step_relays"), level) if method == "lns" else (None, None)
        rows.append(
            [suite, instance.name, len(instance.applications), method, relays, level, met,
             round(seconds, 3), bound, None, *seed]
        )  # fmt: skip
    return rows


def _with_committed(rows: list[list], committed: dict) -> list[list]:
    """Two-step's committed row before each lns row (at the level lns and its seed ran)."""
    out = []
    for row in rows:
        relays, met, seconds = committed.get(row[1], (None, False, None))
        seconds = None if seconds is None else round(seconds, 3)
        out.append([*row[:3], "two-step", relays, row[5], met, seconds, row[8], None, None, None])
        out.append(row)
    return out


_INT_COLUMNS = {2, 4, 8, 9, 10}
_FLOAT_COLUMNS = {5, 7, 11}


def _parsed(row: list[str]) -> list:
    """A results row read back from CSV, typed as :func:`_run` made it."""
    out: list = []
    for k, cell in enumerate(row):
        if k in _INT_COLUMNS or k in _FLOAT_COLUMNS:
            out.append(None if cell == "" else (int(cell) if k in _INT_COLUMNS else float(cell)))
        elif k == 6:
            out.append(cell == "True")
        else:
            out.append(cell)
    return out


def _read_partial(path: Path, signature: str) -> list[list]:
    """The rows of an interrupted run with the same arguments (none if there is no such run)."""
    if not path.is_file():
        return []
    lines = path.read_text().splitlines()
    if not lines or lines[0] != signature:
        raise SystemExit(
            f"lns_gains: {path} holds an interrupted run with other arguments ({lines[:1]});"
            " remove it or use another --out"
        )
    return [_parsed(r) for r in csv.reader(lines[2:])]


def _pair(rows, suite, apps=None):
    """(two-step, lns) relay pairs on instances where both have a configuration."""
    by = defaultdict(dict)
    for r in rows:
        if r[0] == suite and (apps is None or r[2] == apps) and r[4] is not None:
            by[r[1]][r[3]] = r
    return [(v["two-step"], v["lns"]) for v in by.values() if len(v) == 2]


def _seed_check(rows) -> list[str]:
    """Whether lns's two-step seed equals the committed two-step row, instance by instance."""
    pairs = [(a, b) for s in {r[0] for r in rows} for a, b in _pair(rows, s)]
    same = sum(1 for a, b in pairs if b[10] == a[4])
    lines = [
        f"- two-step's rows are the committed `skyhaul bench sim` results of the suite"
        f" (`benchmarks/results/<suite>/sim.csv`, their seconds from `sim_times.csv`); lns"
        f" computes two-step's configuration as its seed, which has the committed two-step"
        f" relays on {same} of {len(pairs)} instances",
    ]
    differ = [(a[1], a[4], b[10]) for a, b in pairs if b[10] != a[4]]
    lines += [
        f"  - {name}: committed two-step {was}, lns's seed {now}" for name, was, now in differ
    ]
    return lines


def report(rows, args, elapsed, resumed: bool = False) -> str:
    """The markdown report."""
    how = (
        "- lns through `skyhaul_opt.solve` (every configuration verified) at target lambda 1"
        if args.two_step == "committed"
        else "- both methods through `skyhaul_opt.solve` (every configuration verified)"
        " at target lambda 1"
    )
    lines = [
        "# lns against two-step",
        "",
        f"- command: `{_command(args)}`",
        f"- {provenance()}; wall time {elapsed:.0f} s"
        + (" (of the last, resumed part)" if resumed else ""),
        how + "; where two-step does not reach it, lns improves two-step's best"
        " configuration at the level two-step reached and the two are compared there",
        *(_seed_check(rows) if args.two_step == "committed" else []),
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
            base = [a[7] for a, _ in pairs if a[7] is not None] or [float("nan")]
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


def _command(args: argparse.Namespace, jobs: bool = True) -> str:
    """The command line that reproduces (and resumes) this run (``jobs``: with ``--jobs``)."""
    words = ["python", "benchmarks/lns_gains.py", "--per-size", str(args.per_size)]
    if args.suites != list(SUITES):
        words += ["--suites", *args.suites]
    if args.two_step != "run":
        words += ["--two-step", args.two_step]
    if jobs:
        words += ["--jobs", str(args.jobs)]
    if args.out != OUT:
        words += [
            "--out",
            str(args.out.relative_to(ROOT) if args.out.is_relative_to(ROOT) else args.out),
        ]
    return " ".join(words)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-size", type=int, default=10)
    parser.add_argument("--suites", nargs="+", default=list(SUITES), choices=SUITES)
    parser.add_argument("--two-step", choices=("run", "committed"), default="run")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    args.out = args.out.resolve()
    committed = (
        {s: _committed_two_step(s) for s in args.suites} if args.two_step == "committed" else {}
    )
    tasks = [(s, str(f), args.two_step) for s in args.suites for f in _sample(s, args.per_size)]
    optima = _milp_optima()
    signature = f"# {_command(args, jobs=False)}"  # any --jobs resumes it
    args.out.mkdir(parents=True, exist_ok=True)
    partial = args.out / "results.partial.csv"
    rows = _read_partial(partial, signature)
    done = {(r[0], r[1]) for r in rows}
    todo = [t for t in tasks if (t[0], read_instance(t[1]).name) not in done]
    if rows:
        print(f"resuming {partial}: {len(done)} of {len(tasks)} instances there", flush=True)
    else:
        atomic_write_text(partial, signature + "\n" + ",".join(HEADER) + "\n")
    begin = time.perf_counter()
    with ProcessPoolExecutor(args.jobs) as pool, partial.open("a", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        for k, found in enumerate(pool.map(_run, todo), start=len(done) + 1):
            for row in found:
                if row[0] == "small":
                    row[9] = optima.get(row[1])
            if args.two_step == "committed":
                found = _with_committed(found, committed[found[0][0]])
            writer.writerows(found)
            handle.flush()
            rows += found
            print(f"{k}/{len(tasks)}: {found[0][0]} {found[0][1]}: two-step {found[0][4]},"
                  f" lns {found[1][4]}", flush=True)  # fmt: skip
    elapsed = time.perf_counter() - begin
    write_csv(args.out / "results.csv", HEADER, rows)
    atomic_write_text(args.out / "report.md", report(rows, args, elapsed, resumed=bool(done)))
    partial.unlink()
    print(f"wrote {args.out / 'report.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
