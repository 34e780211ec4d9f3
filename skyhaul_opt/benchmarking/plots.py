"""Pictures of benchmark results: the paper's two CDF panels, and optimality gaps."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes

from skyhaul_opt.benchmarking.summary import number

METHOD_COLOURS = {
    "steiner-mst": "tab:grey",
    "maxcap": "tab:red",
    "air-part": "tab:orange",
    "two-step": "tab:blue",
    "lns": "tab:purple",
    "two-step-assign": "tab:cyan",
    "min-drone": "tab:green",
    "milp": "black",
}
SIZE_STYLES = ("-", "--", ":", "-.")


def _axes(ax: Axes | None) -> Axes:
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(5, 3.5))
    return ax


def _cdf(rows: Sequence[dict], column: str, scale: float, ax: Axes | None, xlabel: str) -> Axes:
    ax = _axes(ax)
    sizes = sorted({int(r["apps"]) for r in rows})
    methods = [m for m in METHOD_COLOURS if any(r["method"] == m for r in rows)]
    for method in methods:
        for k, size in enumerate(sizes):
            cells = [
                number(r[column])
                for r in rows
                if r["method"] == method and int(r["apps"]) == size and r["status"] == "ok"
            ]
            values = np.sort([v * scale for v in cells if v is not None])
            if len(values) == 0:
                continue
            ax.step(
                values,
                np.arange(1, len(values) + 1) / len(values),
                where="post",
                color=METHOD_COLOURS[method],
                linestyle=SIZE_STYLES[k % len(SIZE_STYLES)],
                label=f"{method}, {size} apps",
            )
    ax.set_xlabel(xlabel)
    ax.set_ylabel("CDF")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    return ax


def plot_relays_cdf(rows: Sequence[dict], ax: Axes | None = None) -> Axes:
    """CDF of the relays each method uses, per method (colour) and size (line style).

    Parameters
    ----------
    rows
        Result rows with ``method``, ``apps``, ``status`` and ``relays``.
    ax
        Axes to draw on; a new figure when ``None``.
    """
    return _cdf(rows, "relays", 1.0, ax, "relay UAVs used")


def plot_satisfaction_cdf(rows: Sequence[dict], ax: Axes | None = None) -> Axes:
    """CDF of the traffic satisfaction (net throughput / net demand, %) per method and size.

    Parameters
    ----------
    rows
        Result rows with ``method``, ``apps``, ``status`` and ``satisfaction``.
    ax
        Axes to draw on; a new figure when ``None``.
    """
    ax = _cdf(rows, "satisfaction", 100.0, ax, "traffic satisfaction (%)")
    ax.set_xlim(0, 102)
    return ax


def plot_relay_gaps(rows: Sequence[dict], ax: Axes | None = None) -> Axes:
    """Per method, how many instances are 0, 1, 2, ... relays above the MILP's optimum.

    Parameters
    ----------
    rows
        Gap rows with ``method`` and ``gap_relays``.
    ax
        Axes to draw on; a new figure when ``None``.
    """
    ax = _axes(ax)
    chains = ("two-step", "air-part", "maxcap", "lns", "two-step-assign")
    methods = [m for m in chains if any(r["method"] == m for r in rows)]
    gaps = {
        m: [int(float(r["gap_relays"])) for r in rows if r["method"] == m and r["gap_relays"]]
        for m in methods
    }
    top = max((max(v) for v in gaps.values() if v), default=0)
    width = 0.8 / max(1, len(methods))
    for k, method in enumerate(methods):
        counts = np.bincount(gaps[method], minlength=top + 1) if gaps[method] else np.zeros(1)
        ax.bar(
            np.arange(len(counts)) + k * width,
            counts,
            width=width,
            color=METHOD_COLOURS[method],
            label=method,
        )
    ax.set_xlabel("relays above the MILP optimum")
    ax.set_ylabel("instances")
    ax.legend()
    return ax
