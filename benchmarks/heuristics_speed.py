"""Benchmark: solve time of two-step, lns and the baselines by instance size, and its growth.

Instances follow the paper's large-scale simulation: applications scattered in a 900 m disc
around the GS, demands uniform in 100-1000 Mbps, 3-radio relays, and a GS with unlimited radios
(a second series gives the GS three radios, so that sessions share GS sectors, with demands
uniform in ``[10, 60] x 40 / apps`` Mbps: 10-60 Mbps at 40 apps, and the same expected total
demand, 1.4 Gbps, at every size, so that three radios can carry it; with 10-60 Mbps at every
size the GS itself saturates at 80 apps and the chain methods time their search for the
highest reachable lambda, not a plan). For each size
(5, 10, 20, 40, 80 applications) and method, the median wall time over the instances is
reported, with the median relays; infeasible draws (a method finds no configuration; for the
chain methods two-step, lns, air-part and maxcap this includes ``TargetNotMetError``, a run
that did not reach lambda 1) are counted, not timed. Every configuration found is checked by
the verifier at the target (the results CSV records its verdict). The growth of two-step's time
is fitted against applications, sessions per GS sector and relays per sector, to set against
the paper's ``O(M (K^3 + N^3))``.

On every instance, in both series, ``lns`` (two-step's configuration improved by verified
moves) runs right after two-step with its default time limit (25 s, counted from its start; its
two-step seed always runs to the end first, so a run can take longer); no time limit is passed.
Per series the report sets lns beside two-step: per size the median times on the instances
where both reached lambda 1, lns's longest run (whatever its outcome), both methods' total
relays and the share lns saves, and whether every 20-application instance finished within
30 s, the target of issue 12 (naming the longest run).

In the 3-radio series two-step also runs with the old exhaustive GS yaw search
(``yaw_search="exhaustive"``) on the same instance, right after the default cached search and
lns, so the two searches are timed side by side in one run; the script stops with an error if
they ever return different configurations. (With an unlimited GS the radial step always takes
the exhaustive search, so there is nothing to compare.)

Run from the repository root::

    python benchmarks/heuristics_speed.py        # writes benchmarks/results/heuristics/

Options: ``--instances N`` per size (default 10), ``--sizes 5 10 20 40 80``,
``--largest-instances N`` at the largest size (default: ``--instances``),
``--exhaustive-up-to N`` (the exhaustive search runs at sizes up to N apps, default 80),
``--seed S`` (default 1), ``--out DIR`` (default benchmarks/results/heuristics/). lns has no
option: it always runs, with its default time limit, so each instance costs up to about 25 s
more than before (a full default run: up to about 90 runs of lns, 40 min).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
from _common import provenance, write_csv

from skyhaul_opt.errors import NoSolutionError, TargetNotMetError
from skyhaul_opt.heuristics.lns.search import DEFAULT_TIME_LIMIT_S
from skyhaul_opt.heuristics.two_step import solve_two_step
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.instance.random_instances import random_document
from skyhaul_opt.methods import Hooks, get_method
from skyhaul_opt.safe_output import atomic_write_text
from skyhaul_opt.verifier import verify
from skyhaul_opt.workload import DEFAULT_LIMITS

OUT = Path(__file__).resolve().parent / "results" / "heuristics"
LNS = "lns"
# lns right after two-step, on the same instance; the exhaustive search runs after lns
METHODS = ("two-step", LNS, "air-part", "maxcap", "steiner-mst", "min-drone")
EXHAUSTIVE = "two-step (exhaustive yaw search)"
# issue 12: at most 30 s per 20-application instance with lns's default time limit
LNS_TARGET_APPS, LNS_TARGET_S = 20, 30.0
HEADER = [
    "gs_radios",
    "apps",
    "instance",
    "method",
    "seconds",
    "relays",
    "feasible",
    "sessions_per_sector",
    "radial_relays_per_sector",
    "outcome",
    "elapsed_seconds",
    "radial_seconds",
]
# outcome: "configuration", "target not met" (TargetNotMetError) or "no solution";
# elapsed_seconds: the run's wall time whatever its outcome; radial_seconds: the radial step's
# share of it (its GS yaw search, the part the two searches differ in), chain methods only
OK, NOT_MET, NONE = "configuration", "target not met", "no solution"


class SearchMismatchError(RuntimeError):
    """The cached and the exhaustive GS yaw search returned different results."""


def _attempt(name, instance, target, yaw_search=None):
    """(seconds, output, outcome): ``output`` is the best configuration's, or ``None``.

    The method runs with its default parameters; ``yaw_search="exhaustive"`` runs two-step
    with the old exhaustive GS yaw search (a benchmark knob, not a parameter of the method).
    """
    method = get_method(name)
    begin = time.perf_counter()
    try:
        if yaw_search is not None:
            out = solve_two_step(instance, target, yaw_search=yaw_search)
        else:
            out = method.run(instance, target, method.params(), DEFAULT_LIMITS, Hooks())
    except TargetNotMetError as error:
        return time.perf_counter() - begin, error.output, NOT_MET
    except NoSolutionError:
        return time.perf_counter() - begin, None, NONE
    return time.perf_counter() - begin, out, OK


def _row(series, size, k, name, instance, target, attempt):
    seconds, out, outcome = attempt
    if outcome != OK:
        return (series, size, k, name, None, None, False, None, None, outcome, seconds, None)
    report = verify(instance, out.configuration, target=target, fairness=False)
    sectors = len({v for v in _sectors(instance, out).values()}) or 1
    return (
        series,
        size,
        k,
        name,
        seconds,
        out.configuration.relay_count,
        report.feasible,
        len(instance.sessions) / sectors,
        out.statistics.get("radial_relays", out.configuration.relay_count) / sectors,
        outcome,
        seconds,
        out.statistics.get("radial_seconds"),
    )


def _same(new, old, where: str) -> None:
    """Raise :class:`SearchMismatchError` unless both searches gave the same result."""
    (_, new_out, new_outcome), (_, old_out, old_outcome) = new, old
    if new_outcome != old_outcome:
        raise SearchMismatchError(
            f"{where}: cached search: {new_outcome}, exhaustive: {old_outcome}"
        )
    if new_out is None or old_out is None:
        if (new_out is None) != (old_out is None):
            raise SearchMismatchError(f"{where}: only one search kept a best configuration")
        return
    a, b = new_out.configuration, old_out.configuration
    if a.relay_count != b.relay_count or a != b:
        raise SearchMismatchError(
            f"{where} ({new_outcome}): the cached search's configuration ({a.relay_count}"
            f" relays, GS yaw {a.ground_station.yaw!r}) differs from the exhaustive search's"
            f" ({b.relay_count} relays, GS yaw {b.ground_station.yaw!r})"
        )


def run(sizes, counts, gs_radios, seed, demand, exhaustive_sizes=()):
    """Rows of ``HEADER``; two-step runs again with the exhaustive search at those sizes.

    ``demand(size)`` is the ``(low, high)`` range of the demands (Mbps) at a size. The methods
    run in the order of ``METHODS`` (lns right after two-step, with its default time limit);
    the exhaustive search runs after lns.
    """
    rows = []
    series = str(gs_radios)
    for size in sizes:
        rng = np.random.default_rng(seed + size)
        for k in range(counts[size]):
            document = random_document(
                rng, f"n{size}-{k}", size, 900.0, gs_radios=gs_radios, demand_mbps=demand(size)
            )
            instance = instance_from_document(document)
            notes, attempts = [], {}
            for name in METHODS:
                target = get_method(name).default_target(get_method(name).params())
                attempt = attempts[name] = _attempt(name, instance, target)
                rows.append(_row(series, size, k, name, instance, target, attempt))
                if name == LNS:
                    notes.append(
                        f"two-step {_relays(attempts['two-step'])} relays in"
                        f" {attempts['two-step'][0]:.2f} s, lns {_relays(attempt)} in"
                        f" {attempt[0]:.2f} s ({attempt[2]})"
                    )
                if name == LNS and size in exhaustive_sizes:
                    cached = attempts["two-step"]
                    old = _attempt("two-step", instance, target, yaw_search="exhaustive")
                    where = f"gs {series}, {size} apps, instance {k} (seed {seed})"
                    _same(cached, old, where)
                    rows.append(_row(series, size, k, EXHAUSTIVE, instance, target, old))
                    notes.append(
                        f"two-step {cached[0]:.2f} s cached, {old[0]:.2f} s exhaustive,"
                        f" same result: {cached[2]}"
                    )
            note = f" ({'; '.join(notes)})" if notes else ""
            print(f"gs {gs_radios}, {size} apps, instance {k}: done{note}", flush=True)
    return rows


def _relays(attempt) -> str:
    """The relays of an attempt's configuration, or ``-`` without one."""
    out = attempt[1]
    return "-" if out is None else str(out.configuration.relay_count)


def shared_gs_demand(size: int) -> tuple[float, float]:
    """Demand range (Mbps) of the 3-radio series: 10-60 Mbps at 40 apps, scaled by 40 / size."""
    scale = 40.0 / size
    return 10.0 * scale, 60.0 * scale


def _sectors(instance, out):
    from skyhaul_opt.heuristics.radial import sectors_at

    return sectors_at(instance, out.configuration.ground_station.yaw)


def _slope(x, y) -> float:
    x, y = np.log(np.asarray(x, float)), np.log(np.asarray(y, float))
    return float(np.polyfit(x, y, 1)[0])


def _sizes(values) -> str:
    return ", ".join(map(str, values))


def _command(args) -> str:
    """The command line that reproduces the run (defaults of seed and out left out)."""
    parts = [
        "python benchmarks/heuristics_speed.py",
        f"--instances {args.instances}",
        f"--sizes {' '.join(map(str, args.sizes))}",
    ]
    if args.largest_instances is not None:
        parts.append(f"--largest-instances {args.largest_instances}")
    parts.append(f"--exhaustive-up-to {args.exhaustive_up_to}")
    if args.seed != 1:
        parts.append(f"--seed {args.seed}")
    if args.out != OUT:
        parts.append(f"--out {args.out}")
    return " ".join(parts)


def _comparison(rows, series, sizes) -> list[str]:
    """The cached and the exhaustive search side by side, per size, and their growth."""
    pick = {
        (r[1], r[2], r[3]): r for r in rows if r[0] == series and r[3] in ("two-step", EXHAUSTIVE)
    }
    lines = [
        "### Two-step: cached vs exhaustive GS yaw search",
        "",
        "Measured side by side in one run: on each instance two-step ran with the cached search"
        " (the default) and, after lns, with the old exhaustive one (`yaw_search="
        '"exhaustive"`); on every instance both returned the same result (relay count and'
        " configuration equal, also for the best configuration of a run that did not reach"
        " lambda 1; the script stops otherwise). Speed-up: the median over the instances of"
        " each instance's exhaustive time / cached time, on instances where both found a"
        " configuration; two-step's time includes its angular step, the same code in both"
        " runs, so the radial step's own times (where the GS yaw search runs) are given too.",
        "",
        "| apps | instances | cached s | exhaustive s | median speed-up (old/new) |"
        " radial step alone: cached s / exhaustive s, median speed-up |"
        " did not reach lambda 1: count: cached s / exhaustive s, median speed-up |",
        "|---|---|---|---|---|---|---|",
    ]
    fitted = {"two-step": [], EXHAUSTIVE: []}
    for size in sizes:
        pairs = [
            (pick[(size, k, "two-step")], pick[(size, k, EXHAUSTIVE)])
            for (s, k, m) in pick
            if s == size and m == EXHAUSTIVE
        ]
        count = len({k for (s, k, m) in pick if s == size})
        if not pairs:
            alone = [r[4] for (s, _, m), r in pick.items() if s == size and r[4] is not None]
            cached = f"{statistics.median(alone):.3f}" if alone else "-"
            lines.append(f"| {size} | {count} | {cached} | not run | - | - | - |")
            continue
        done = [(new, old) for new, old in pairs if new[4] is not None and old[4] is not None]
        missed = [(new, old) for new, old in pairs if new[9] == NOT_MET]
        failed = len(pairs) - len(done)
        if done:
            new_median = statistics.median(n[4] for n, _ in done)
            old_median = statistics.median(o[4] for _, o in done)
            ratio = statistics.median(o[4] / n[4] for n, o in done)
            fitted["two-step"].append((size, new_median))
            fitted[EXHAUSTIVE].append((size, old_median))
            cells = [f"{new_median:.3f}", f"{old_median:.3f}", f"{ratio:.1f}x"]
            radial = [(n[11], o[11]) for n, o in done if n[11] and o[11]]
            cells.append(
                f"{statistics.median(n for n, _ in radial):.3f}"
                f" / {statistics.median(o for _, o in radial):.3f},"
                f" {statistics.median(o / n for n, o in radial):.1f}x"
                if radial
                else "-"
            )
        else:
            cells = ["-", "-", "-", "-"]
        if failed:
            cells[2] += f" ({len(done)} of {len(pairs)}; {failed} infeasible)"
        if missed:
            cells.append(
                f"{len(missed)}: {statistics.median(n[10] for n, _ in missed):.3f}"
                f" / {statistics.median(o[10] for _, o in missed):.3f},"
                f" {statistics.median(o[10] / n[10] for n, o in missed):.1f}x"
            )
        else:
            cells.append("-")
        lines.append(f"| {size} | {count} | " + " | ".join(cells) + " |")
    if len(fitted[EXHAUSTIVE]) >= 2:
        on = [s for s, _ in fitted[EXHAUSTIVE]]
        cached = _slope(on, [t for _, t in fitted["two-step"]])
        exhaustive = _slope(on, [t for _, t in fitted[EXHAUSTIVE]])
        lines += [
            "",
            f"Over the sizes where both found configurations ({_sizes(on)} apps), two-step"
            f" time grows as apps^{cached:.2f} with the cached search and as"
            f" apps^{exhaustive:.2f} with the exhaustive one (least-squares fit of log median"
            " time against log apps).",
        ]
    return [*lines, ""]


def lns_comparison(rows: list[tuple], series: str, sizes: list[int]) -> list[str]:
    """The report's section "lns vs two-step" of one series, per size, and issue 12's target.

    Parameters
    ----------
    rows
        Rows of ``HEADER`` (those of other series and methods are ignored).
    series
        The series (``gs_radios`` column) to report.
    sizes
        The sizes (applications) to report, in order.

    Returns
    -------
    list[str]
        Markdown lines: the section's heading, table and sentences, then a blank line.
    """
    pick = {(r[1], r[2], r[3]): r for r in rows if r[0] == series and r[3] in ("two-step", LNS)}
    lines = [
        "### lns vs two-step",
        "",
        f"Measured side by side in one run: on each instance lns ran right after two-step with"
        f" its default time limit ({DEFAULT_TIME_LIMIT_S:g} s, counted from its start; its"
        " two-step seed always runs to the end first, so a run can take longer). Medians and"
        " relay totals are over the instances where both reached lambda 1; lns max s is its"
        " longest run on any instance of"
        " the size, whatever its outcome; saved: (two-step relays - lns relays) / two-step"
        " relays, over those totals.",
        "",
        "| apps | instances | two-step median s | lns median s | lns max s |"
        " two-step relays total | lns relays total | relays saved |",
        "|---|---|---|---|---|---|---|---|",
    ]
    rejected, checked = [], 0
    for size in sizes:
        pairs = [
            (pick[(s, k, "two-step")], r)
            for (s, k, m), r in pick.items()
            if s == size and m == LNS and (s, k, "two-step") in pick
        ]
        if not pairs:
            continue
        both = [(two, lns) for two, lns in pairs if two[4] is not None and lns[4] is not None]
        rejected += [lns for _, lns in both if not lns[6]]
        checked += len(both)
        count = str(len(pairs))
        if len(both) < len(pairs):
            outcomes = Counter(
                f"two-step {two[9]}, lns {lns[9]}" for two, lns in pairs if (two, lns) not in both
            )
            count += (
                f" ({len(both)} compared; "
                + ", ".join(f"{n}: {what}" for what, n in sorted(outcomes.items()))
                + ")"
            )
        longest = f"{max(lns[10] for _, lns in pairs):.3f}"
        if not both:
            lines.append(f"| {size} | {count} | - | - | {longest} | - | - | - |")
            continue
        two_total = sum(two[5] for two, _ in both)
        lns_total = sum(lns[5] for _, lns in both)
        saved = f"{100 * (two_total - lns_total) / two_total:.1f} %" if two_total else "-"
        lines.append(
            f"| {size} | {count} | {statistics.median(two[4] for two, _ in both):.3f} |"
            f" {statistics.median(lns[4] for _, lns in both):.3f} | {longest} |"
            f" {two_total} | {lns_total} | {saved} |"
        )
    lines += ["", _lns_target(pick, series), ""]
    if rejected:
        lines.append(
            f"The verifier rejected {len(rejected)} of {checked} lns configurations at lambda 1: "
            + ", ".join(f"{r[1]} apps, instance {r[2]}" for r in rejected)
            + " (counted above as found; see the results CSV)."
        )
    else:
        lines.append(
            f"The verifier accepted every lns configuration at lambda 1 ({checked} of {checked})."
        )
    return [*lines, ""]


def _lns_target(pick, series) -> str:
    """Issue 12's target, measured: every 20-app instance within 30 s, with the maximum."""
    runs = sorted(
        (r for (s, _, m), r in pick.items() if s == LNS_TARGET_APPS and m == LNS),
        key=lambda r: r[10],
    )
    target = (
        f"Issue 12's target (at most {LNS_TARGET_S:g} s per {LNS_TARGET_APPS}-application"
        " instance with the default time limit)"
    )
    if not runs:
        return (
            f"{target} is not measured in this series: the run has no"
            f" {LNS_TARGET_APPS}-application instance."
        )
    longest = runs[-1]
    over = [r for r in runs if r[10] > LNS_TARGET_S]
    verdict = (
        f"met in this series, measured: all {len(runs)} {LNS_TARGET_APPS}-application"
        f" instances finished within {LNS_TARGET_S:g} s"
        if not over
        else f"not met in this series, measured: {len(over)} of {len(runs)}"
        f" {LNS_TARGET_APPS}-application instances took longer than {LNS_TARGET_S:g} s"
    )
    return (
        f"{target} is {verdict}; the longest lns run took {longest[10]:.2f} s"
        f" (instance {longest[2]}, outcome: {longest[9]})."
    )


def report(rows, args, counts, exhaustive_sizes, elapsed) -> str:
    """The Markdown report."""
    per_size = ", ".join(f"{s} apps: {counts[s]}" for s in args.sizes)
    where = f"{_sizes(exhaustive_sizes)} apps (3-radio series only)" if exhaustive_sizes else "none"
    lines = [
        "# Two-step, lns and baselines: solve time by instance size",
        "",
        f"- command: `{_command(args)}`",
        f"- {provenance()}",
        f"- run: instances per size and series {per_size} (seed {args.seed}); the exhaustive"
        f" GS yaw search ran at {where}; total wall time {elapsed / 60:.1f} min",
        "- instances: applications scattered in a 900 m disc, 3-radio relays; series `unlimited`"
        " (the paper's GS, 100-1000 Mbps) and `3` (a GS with three radios, demands uniform in"
        " [10, 60] x 40 / apps Mbps: 10-60 Mbps at 40 apps and the same expected total demand,"
        " 1.4 Gbps, at every size, so that its sectors can carry every session)",
        "- time: wall time of the method alone (the verifier run afterwards is not counted);"
        " median over the instances where the method found a configuration; lns ran right"
        f" after two-step with its default time limit ({DEFAULT_TIME_LIMIT_S:g} s from its"
        " start, after its two-step seed has run to the end)",
        "- infeasible: the method returned no configuration at the target; for the chain"
        " methods (two-step, lns, air-part, maxcap) this means it did not reach lambda 1 (they"
        " then"
        " raise TargetNotMetError with a best configuration at a lower lambda, not counted"
        " here); the results CSV records each run's outcome and its wall time whatever the"
        " outcome",
        "",
    ]
    for series in sorted({r[0] for r in rows}):
        lines += [
            f"## GS radios: {series}",
            "",
            "| apps | " + " | ".join(f"{m} s (relays)" for m in METHODS) + " |",
            "|---|" + "---|" * len(METHODS),
        ]
        sizes = sorted({r[1] for r in rows if r[0] == series})
        for size in sizes:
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
                f"two-step time grows as apps^{_slope(by_size, medians):.2f}"
                f" (fit over {_sizes(by_size)} apps);"
                f" sessions per GS sector K = {', '.join(f'{v:.1f}' for v in per_k)} and"
                f" radial relays per sector N = {', '.join(f'{v:.1f}' for v in per_n)}"
                f" give time ~ K^{_slope(per_k, medians):.2f} ~ N^{_slope(per_n, medians):.2f}"
                " (the paper bounds it by O(M (K^3 + N^3))).",
            ]
        lines.append("")
        if any(r[0] == series and r[3] == LNS for r in rows):
            lines += lns_comparison(rows, series, sizes)
        if any(r[0] == series and r[3] == EXHAUSTIVE for r in rows):
            lines += _comparison(rows, series, sizes)
    return "\n".join(lines)


def main() -> int:
    """Run both series, print and write the report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instances", type=int, default=10, help="instances per size")
    parser.add_argument("--sizes", type=int, nargs="+", default=[5, 10, 20, 40, 80])
    parser.add_argument(
        "--largest-instances",
        type=int,
        default=None,
        help="instances at the largest size (default: --instances)",
    )
    parser.add_argument(
        "--exhaustive-up-to",
        type=int,
        default=80,
        metavar="APPS",
        help="run the exhaustive GS yaw search at sizes up to this many apps (default 80)",
    )
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", type=Path, default=OUT, help="output folder")
    args = parser.parse_args()
    if args.instances < 1 or (args.largest_instances is not None and args.largest_instances < 1):
        parser.error("--instances and --largest-instances must be at least 1")
    args.sizes = sorted(set(args.sizes))
    counts = {size: args.instances for size in args.sizes}
    if args.largest_instances is not None:
        counts[args.sizes[-1]] = args.largest_instances
    exhaustive_sizes = [s for s in args.sizes if s <= args.exhaustive_up_to]
    begin = time.perf_counter()
    rows = run(args.sizes, counts, "unlimited", args.seed, lambda size: (100.0, 1000.0))
    # three GS radios must carry every session: the total demand stays that of 40 apps at
    # 10-60 Mbps, so that the GS is not saturated at any size
    rows += run(args.sizes, counts, 3, args.seed, shared_gs_demand, exhaustive_sizes)
    elapsed = time.perf_counter() - begin
    args.out.mkdir(parents=True, exist_ok=True)
    text = report(rows, args, counts, exhaustive_sizes, elapsed)
    atomic_write_text(args.out / "report.md", text)
    write_csv(args.out / "results.csv", HEADER, rows)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
