"""GS readings: which one a suite has, and the paper's claims under each, side by side.

The paper's GS has "enough radio capacity to satisfy the net traffic demand". The paradise
suites read that four ways, with the same draws: ``paradise`` (unlimited: every session its own
aligned GS radio), ``paradise-enough`` (``M = ceil(total demand / radio cap)`` evenly spaced
radios), ``paradise-enough1`` (``M + 1``) and ``paradise-enough2`` (``M + 2``).

:func:`gs_reading` says which reading a suite's instances have (the sim report's "GS reading"
line). :func:`write_sim_readings` (``benchmarks/sim_readings.py``) reads the ``sim.csv`` of each
of the four suites that has results and writes ``sim_readings.md``: one table per claim of the
paper with a column per reading, then, per reading, the reachability of ``lambda = 1`` and each
method's outcomes. Every figure comes from :mod:`skyhaul_opt.benchmarking.sim_report`, so it is
the figure each suite's own ``sim_report.md`` shows.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import cast

from skyhaul_opt.benchmarking.run_folder import read_results, recorded_context
from skyhaul_opt.benchmarking.sim import FIELDS, METHODS
from skyhaul_opt.benchmarking.sim_claims import ClaimFigure, paper_claims
from skyhaul_opt.benchmarking.sim_figures import (
    OPTIONAL_FIELDS,
    method_outcomes,
    reachability,
)
from skyhaul_opt.benchmarking.sim_report import paradise_readings
from skyhaul_opt.benchmarking.summary import fmt
from skyhaul_opt.instance.model import Instance, RadioLayout
from skyhaul_opt.safe_output import atomic_write_text

REPORT_NAME = "sim_readings.md"


def _evenly_spaced(layout: RadioLayout) -> bool:
    if not layout.count:
        return False
    even = RadioLayout.equally_spaced(layout.count).offsets
    assert layout.offsets is not None and even is not None  # both have a radio count
    return all(math.isclose(a, b, abs_tol=1e-9) for a, b in zip(layout.offsets, even, strict=True))


def _needed(instance: Instance) -> int:
    """``M = max(1, ceil(total demand / radio cap))``, the ``enough`` rule's radio count."""
    return max(1, math.ceil(sum(s.demand for s in instance.sessions) / instance.profile.cap))


def gs_reading(instances: Sequence[Instance]) -> str:
    """Which GS reading a suite's instances have, as a phrase for the report.

    ``unlimited`` (every session its own aligned GS radio), ``enough`` / ``enough+K`` (``M``
    or ``M + K`` radios on every instance, ``M = max(1, ceil(total demand / radio cap))``, as
    ``skyhaul generate --gs-radios`` makes them), ``N`` radios on every instance, else
    ``mixed``.

    Parameters
    ----------
    instances
        The suite's instances.

    Returns
    -------
    str
        The reading, with its radio counts.
    """
    if not instances:
        return "unknown (no instances)"
    layouts = [i.ground_station for i in instances]
    unlimited = sum(1 for layout in layouts if layout.unlimited)
    if unlimited == len(layouts):
        return f"unlimited: every session its own aligned GS radio ({len(layouts)} instances)"
    if unlimited:
        return f"mixed: unlimited GS on {unlimited}, GS radios on {len(layouts) - unlimited}"
    counts = cast("list[int]", [layout.count for layout in layouts])  # none is unlimited
    spaced = " evenly spaced" if all(_evenly_spaced(layout) for layout in layouts) else ""
    span = f"{min(counts)}-{max(counts)}" if min(counts) < max(counts) else f"{counts[0]}"
    extras = {c - _needed(i) for c, i in zip(counts, instances, strict=True)}
    caps = {i.profile.cap for i in instances}
    if len(extras) == 1 and min(extras) >= 0 and len(caps) == 1:
        k = extras.pop()
        rule, radios = ("enough", "M") if k == 0 else (f"enough+{k}", f"M + {k}")
        return (
            f"{rule}: {radios}{spaced} GS radios on every instance, M = ceil(total demand /"
            f" {fmt(caps.pop(), 0)} Mbps) ({span} radios; {len(layouts)} instances)"
        )
    if len(set(counts)) == 1:
        return f"{span}{spaced} GS radios on every instance ({len(layouts)} instances)"
    return f"mixed: {span}{spaced} GS radios ({len(layouts)} instances)"


@dataclass(frozen=True)
class Reading:
    """One GS reading's results folder, as read.

    Attributes
    ----------
    rule
        The reading (``unlimited``, ``enough``, ``enough+1``, ``enough+2``).
    suite
        Its suite's name.
    folder
        Its results folder.
    rows
        The complete tasks' rows of its ``sim.csv``; ``None`` when there is no such file.
    recorded
        What the folder records of its run (:func:`recorded_context`).
    expected
        Instances in the suite (from its ``suite.json``), ``None`` when not at hand.
    """

    rule: str
    suite: str
    folder: Path
    rows: list[dict[str, str]] | None
    recorded: dict[str, str] = field(default_factory=dict)
    expected: int | None = None


def _suite_size(instances: Path | None, suite: str) -> int | None:
    manifest = None if instances is None else instances / suite / "suite.json"
    if manifest is None or not manifest.is_file():
        return None
    try:
        return len(json.loads(manifest.read_text(encoding="utf-8"))["instances"])
    except (ValueError, KeyError, TypeError):
        return None


_GS_LINE = re.compile(r"- GS reading: (.*)")


def _report_reading(folder: Path) -> str | None:
    """The "GS reading" line of a folder's ``sim_report.md`` (reports since it has one)."""
    report = folder / "sim_report.md"
    if not report.is_file():
        return None
    found = [_GS_LINE.fullmatch(line) for line in report.read_text(encoding="utf-8").splitlines()]
    return next((m[1] for m in found if m), None)


def load_readings(results: Path, instances: Path | None = None) -> list[Reading]:
    """Read the results of the four paradise readings, those that exist.

    Parameters
    ----------
    results
        The folder holding one results folder per suite (``benchmarks/results``).
    instances
        The folder holding the suite folders (``instances``), for their sizes; optional.

    Returns
    -------
    list of Reading
        One per reading, in the order unlimited, enough, enough+1, enough+2.
    """
    readings = []
    for rule, suite in paradise_readings().items():
        folder = results / suite
        rows = read_results(folder / "sim.csv", FIELDS, OPTIONAL_FIELDS)
        recorded = recorded_context(folder, "sim") if rows is not None else {}
        if rows is not None and (gs := _report_reading(folder)):
            recorded["ground_station"] = gs
        readings.append(Reading(rule, suite, folder, rows, recorded, _suite_size(instances, suite)))
    return readings


def _row(cells: Sequence[object]) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def _table(header: Sequence[str], body: Sequence[Sequence[object]]) -> list[str]:
    return [_row(header), "|" + "---|" * len(header), *(_row(cells) for cells in body)]


def _run_cell(recorded: dict[str, str]) -> str:
    """The command and provenance a folder's report records, and its run record's identity."""
    command = recorded.get("command")
    return (
        (f"`{command}`;" if command else "command not recorded;")
        + f" {recorded.get('provenance', 'provenance not recorded (no sim_report.md)')};"
        f" seed {recorded.get('seed', '?')}, instances sha256"
        f" {recorded.get('instances_sha256', '?')[:12]}"
    )


def _folder_table(readings: Sequence[Reading], base: Path | None) -> list[str]:
    body = []
    for r in readings:
        where = r.folder.relative_to(base) if base and r.folder.is_relative_to(base) else r.folder
        if r.rows is None:
            body.append((r.rule, f"`{where}`", "missing: no sim.csv", "-", "-"))
            continue
        done = len({row["instance"] for row in r.rows})
        of = f" of {r.expected}" if r.expected is not None else ""
        complete = "" if r.expected is None or done >= r.expected else " (incomplete)"
        gs = r.recorded.get("ground_station", "not in its report")
        body.append(
            (r.rule, f"`{where}`", f"{done}{of} instances{complete}", _run_cell(r.recorded), gs)
        )
    header = ("reading", "folder", "results", "run (its report and run record)", "its GS reading")
    return _table(header, body)


def _sizes(readings: Sequence[Reading]) -> list[int]:
    return sorted({int(row["apps"]) for r in readings if r.rows for row in r.rows})


def _claim_tables(readings: Sequence[Reading], sizes: list[int]) -> list[str]:
    """One table per claim: a row per size, the paper's figure, a column per reading."""
    figures = {
        (r.rule, f.claim, f.size): f
        for r in readings
        if r.rows is not None
        for f in paper_claims(r.rows)
    }
    lines: list[str] = []
    for claim, over in dict.fromkeys((f.claim, f.over) for f in figures.values()):
        papers = {f.size: f.paper for f in figures.values() if f.claim == claim}
        body = [
            [size, papers.get(size, "-")]
            + [_claim_cell(r, figures.get((r.rule, claim, size))) for r in readings]
            for size in sizes
        ]
        lines += ["", f"## {claim}", "", f"n: {over}.", ""]
        lines += _table(("apps", "paper", *(r.rule for r in readings)), body)
    return lines


def _claim_cell(reading: Reading, figure: ClaimFigure | None) -> str:
    if reading.rows is None:
        return "missing"
    return "-" if figure is None else f"{figure.ours} (n = {figure.n})"


def _per_size_table(
    readings: Sequence[Reading], sizes: list[int], cell: Callable[[list[dict], int], str]
) -> list[str]:
    body = [
        [size, *("missing" if r.rows is None else cell(r.rows, size) for r in readings)]
        for size in sizes
    ]
    return _table(("apps", *(r.rule for r in readings)), body)


def _proven(rows: list[dict], size: int) -> str:
    r = reachability(rows, size)
    if not r.instances:
        return "-"
    unknown = (
        f" (bound unknown on {r.instances - r.bound_known})" if r.bound_known < r.instances else ""
    )
    return f"{r.proven_unreachable} of {r.instances}{unknown}"


def _not_found(rows: list[dict], size: int) -> str:
    r = reachability(rows, size)
    return f"{r.not_found} of {r.instances}" if r.instances else "-"


def _method_cell(rows: list[dict], method: str, size: int) -> str:
    o = method_outcomes(rows, method, size)
    if not o.instances:
        return "-"
    text = f"{o.ok}/{o.instances}"
    if o.not_met:
        text += f"; not met {o.not_met}, median best lambda {fmt(o.median_not_met, 3)}"
    return text + (f"; no result {o.no_results}" if o.no_results else "")


def _method_table(readings: Sequence[Reading], sizes: list[int]) -> list[str]:
    body = [
        [
            method,
            size,
            *(
                "missing" if r.rows is None else _method_cell(r.rows, method, size)
                for r in readings
            ),
        ]
        for method in METHODS
        for size in sizes
    ]
    return _table(("method", "apps", *(r.rule for r in readings)), body)


def readings_markdown(
    readings: Sequence[Reading], command: str, provenance: str, base: Path | None = None
) -> str:
    """The side-by-side report of the GS readings.

    Parameters
    ----------
    readings
        What :func:`load_readings` read.
    command, provenance
        How this report was made (recorded in its header).
    base
        Show folders relative to it (the repository root).

    Returns
    -------
    str
        The Markdown.
    """
    sizes = _sizes(readings)
    missing = [f"{r.rule} (`{r.suite}`)" for r in readings if r.rows is None]
    suites = "; ".join(f"{r.rule} = `{r.suite}`" for r in readings)
    lines = [
        "# The paper's claims under four readings of its GS",
        "",
        f"- command: `{command}`",
        f"- {provenance}",
        f"- readings: {suites}; the same draws, only the GS radios differ (unlimited: every"
        " session its own aligned GS radio; enough+K: M + K evenly spaced GS radios, M ="
        " ceil(total demand / radio cap))",
        "- every figure is computed by `skyhaul_opt.benchmarking.sim_report`, as in each"
        " suite's own `sim_report.md`; n is the number of instances a figure is taken over",
        f"- missing: {', '.join(missing) if missing else 'none'}",
        "",
        "## Folders read",
        "",
        *_folder_table(readings, base),
        *_claim_tables(readings, sizes),
        "",
        "## Instances where lambda = 1 is proven unreachable (GS capacity bound < 1)",
        "",
        *_per_size_table(readings, sizes, _proven),
        "",
        "## Instances where lambda = 1 was not found (no chain method reached it, not proven"
        " unreachable)",
        "",
        *_per_size_table(readings, sizes, _not_found),
        "",
        "## Reached lambda = 1 per method (ok / instances; target not met: median best lambda)",
        "",
        *_method_table(readings, sizes),
        "",
    ]
    return "\n".join(lines)


def write_sim_readings(
    results: Path,
    out: Path,
    command: str,
    provenance: str,
    instances: Path | None = None,
    base: Path | None = None,
) -> Path:
    """Read the four readings' results and write ``OUT/sim_readings.md`` (atomically).

    Parameters
    ----------
    results
        The folder with one results folder per suite.
    out
        Where the report goes (created if missing).
    command, provenance
        Recorded in the report's header.
    instances
        The folder with the suite folders, for their sizes; optional.
    base
        Show folders relative to it; optional.

    Returns
    -------
    Path
        The report written.
    """
    readings = load_readings(results, instances)
    out.mkdir(parents=True, exist_ok=True)
    path = out / REPORT_NAME
    atomic_write_text(path, readings_markdown(readings, command, provenance, base))
    return path
