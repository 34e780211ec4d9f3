"""Readable text renderings of verification reports."""

from __future__ import annotations

import math
from collections.abc import Sequence

from skyhaul_opt.verifier.report import VerificationReport


def table(header: Sequence[str], rows: Sequence[Sequence[str]], text_columns: int = 1) -> str:
    """A plain-text table: numbers right-aligned, text (the first and last columns) left."""
    widths = [max(len(str(c)) for c in column) for column in zip(header, *rows, strict=True)]
    last = len(widths) - 1

    def line(cells: Sequence[str]) -> str:
        parts = [
            str(c).ljust(w) if i == 0 or (i == last and text_columns > 1) else str(c).rjust(w)
            for i, (c, w) in enumerate(zip(cells, widths, strict=True))
        ]
        return "  ".join(parts).rstrip()

    rule = "  ".join("-" * w for w in widths)
    return "\n".join([line(header), rule, *(line(r) for r in rows)])


def _radio(radio: int | None) -> str:
    return "own" if radio is None else str(radio)


def _number(value: float, digits: int = 1) -> str:
    return f"{value:.{digits}f}" if math.isfinite(value) else "inf"


def sessions_table(report: VerificationReport) -> str:
    """Per session: demand, max-min fair throughput, satisfaction, its GS(s) and route.

    The GS column appears for multi-GS instances only.
    """
    rows = []
    for s in report.sessions:
        route = " | ".join(
            "->".join(path) + ("" if fraction == 1.0 else f" ({fraction:.0%})")
            for path, fraction in s.paths
        )
        row = [s.id, _number(s.demand), _number(s.throughput), f"{s.satisfaction:.1%}"]
        if report.multi_gs:
            row.append(",".join(dict.fromkeys(s.ground_stations)) or "-")
        rows.append([*row, route + ("" if s.valid else "  [broken]")])
    header = ["session", "demand Mbps", "throughput Mbps", "satisfied"]
    header += ["GS"] * report.multi_gs + ["route"]
    return table(header, rows, text_columns=2)


def uplinks_table(report: VerificationReport) -> str:
    """Per GS with a finite uplink: the traffic it must carry, its capacity, utilization."""
    rows = [
        [
            u.ground_station,
            _number(u.carried),
            _number(u.capacity),
            _number(u.utilization, 3),
            ("DOWN" if u.capacity <= 0 else "OVERLOADED") if u.overloaded else "ok",
        ]
        for u in report.uplinks
    ]
    header = ["GS uplink", "carried Mbps", "capacity Mbps", "utilization", "status"]
    return table(header, rows, text_columns=2)


def links_table(report: VerificationReport) -> str:
    """Per link: distance, radios, angles, capacity, load and air-time."""
    rows = [
        [
            f"{link.u}-{link.v}",
            _number(link.distance),
            f"{_radio(link.radio_u)}/{_radio(link.radio_v)}",
            f"{math.degrees(link.alpha_u):+.1f}/{math.degrees(link.alpha_v):+.1f}",
            _number(link.capacity),
            _number(link.load),
            _number(link.airtime, 3),
        ]
        for link in report.links
    ]
    header = ["link", "dist m", "radios", "alpha deg", "cap Mbps", "load Mbps", "air-time"]
    return table(header, rows)


def radios_table(report: VerificationReport) -> str:
    """Per radio: its links and utilization."""
    rows = [
        [
            r.label,
            str(len(r.links)),
            _number(r.utilization, 3),
            "OVERLOADED" if r.overloaded else "ok",
        ]
        for r in report.radios
    ]
    return table(["radio", "links", "utilization", "status"], rows, text_columns=2)


def verdict(report: VerificationReport) -> str:
    """The verdict with every reason and warning."""
    lines = [
        f"relays {report.relay_count}, lambda {report.lam:.4f} (target {report.target:g})"
        + (
            f", traffic satisfaction {report.traffic_satisfaction:.1%}"
            if report.traffic_satisfaction is not None
            else ""
        ),
        "FEASIBLE" if report.feasible else "INFEASIBLE",
    ]
    lines += [f"  reason: {r}" for r in report.reasons]
    lines += [f"  warning: {w}" for w in report.warnings]
    return "\n".join(lines)


def render_report(report: VerificationReport) -> str:
    """The full report: links, radios, sessions, verdict."""
    parts = []
    if report.links:
        parts += ["links", links_table(report), "", "radios", radios_table(report), ""]
    if report.uplinks:
        parts += ["uplinks", uplinks_table(report), ""]
    parts += ["sessions", sessions_table(report), "", verdict(report)]
    return "\n".join(parts)
