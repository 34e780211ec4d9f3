"""The paper's simulation claims, figure by figure, from the rows of ``skyhaul bench sim``.

Each claim of the paper's section "Large Scale Simulations" becomes a :class:`ClaimFigure` per
size: the paper's figure, ours, and the instances it is taken over. The arithmetic is that of
:mod:`.sim_figures`, so the suite reports and the readings report agree.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import cast

from skyhaul_opt.benchmarking.sim_figures import (
    LAMBDA_TOLERANCE,
    by_instance,
    instance_bound,
    paired_relays,
    percent,
    proven_unreachable,
    rows_of,
    sizes_of,
)
from skyhaul_opt.benchmarking.summary import fmt, mean, median, values

PAPER_STEINER_SATISFACTION = {5: 75.0, 10: 45.0, 20: 22.0}


@dataclass(frozen=True)
class ClaimFigure:
    """One of the paper's claims at one size, as measured on a suite's results.

    Attributes
    ----------
    claim
        The claim (a table row's label).
    size
        The number of applications.
    paper
        The paper's figure, as text (``-`` where it gives none).
    ours
        Our figure, as text (``-`` where there is no data).
    n
        The instances it is taken over.
    over
        Which instances those are.
    """

    claim: str
    size: int
    paper: str
    ours: str
    n: int
    over: str


STEINER_CLAIM = "Steiner-MST median traffic satisfaction"
RATIO_CLAIM = "MaxCap relays / Steiner-MST relays (ratio of means)"
FULL_CLAIM = "SkyHaul at 100 % satisfaction"
REDUCTIONS = (
    ("air-part", "maxcap", "Air-Part: fewer relays than MaxCap", "30-50 %"),
    ("two-step", "air-part", "SkyHaul: fewer relays than Air-Part", "15-40 %"),
)
AT_ONE = " (of means; median per instance), both at lambda = 1"
AT_EQUAL = " (median per instance), both verified at equal lambda"


def _steiner_claim(rows: Sequence[dict], size: int) -> ClaimFigure:
    mine = values(rows_of(rows, "steiner-mst", size), "satisfaction")
    paper = PAPER_STEINER_SATISFACTION.get(size)
    return ClaimFigure(
        STEINER_CLAIM,
        size,
        f"{fmt(paper, 0)} %" if paper else "-",
        percent(None if not mine else 100 * cast(float, median(mine))),  # non-empty: a float
        len(mine),
        "instances where Steiner-MST returned a verified configuration",
    )


def _ratio_claim(rows: Sequence[dict], size: int) -> ClaimFigure:
    steiner = {r["instance"]: float(r["relays"]) for r in rows_of(rows, "steiner-mst", size)}
    pairs = [
        (float(r["relays"]), steiner[r["instance"]])
        for r in rows_of(rows, "maxcap", size)
        if r["instance"] in steiner
    ]
    maxcap, tree = mean([m for m, _ in pairs]), mean([s for _, s in pairs])
    ratio = None if not maxcap or not tree else maxcap / tree
    return ClaimFigure(
        RATIO_CLAIM,
        size,
        "about 4x" if size == 20 else "-",
        f"{fmt(ratio, 2)}x" if ratio is not None else "-",
        len(pairs),
        "instances where MaxCap reached lambda = 1 and Steiner-MST returned a configuration",
    )


def _reduction_claims(rows: Sequence[dict], size: int) -> list[ClaimFigure]:
    figures = []
    for better, worse, claim, paper in REDUCTIONS:
        one = paired_relays(rows, better, worse, size)
        figures.append(
            ClaimFigure(
                claim + AT_ONE,
                size,
                paper,
                f"{percent(one.of_means)}; {percent(one.median_reduction)}",
                one.n,
                f"instances where {better} and {worse} both reached lambda = 1",
            )
        )
        equal = paired_relays(rows, better, worse, size, at_one=False)
        unequal = f"; {equal.unequal} more at unequal lambdas" if equal.unequal else ""
        figures.append(
            ClaimFigure(
                claim + AT_EQUAL,
                size,
                paper,
                percent(equal.median_reduction) + unequal,
                equal.n,
                f"instances where {better} and {worse} both returned a verified configuration"
                f" at lambdas within {LAMBDA_TOLERANCE:g} of each other (both at lambda = 1, or"
                " both short of it alike); instances at unequal lambdas are counted, not compared",
            )
        )
    return figures


def _full_claim(rows: Sequence[dict], size: int) -> ClaimFigure:
    every = rows_of(rows, "two-step", size, None)
    full = sum(
        1 for r in rows_of(rows, "two-step", size) if float(r["lambda"]) >= 1 - LAMBDA_TOLERANCE
    )
    proven = sum(
        1 for mine in by_instance(every, size).values() if proven_unreachable(instance_bound(mine))
    )
    note = f" (lambda = 1 proven unreachable on {proven})" if proven else ""
    return ClaimFigure(
        FULL_CLAIM,
        size,
        "all",
        f"{full}/{len(every)} instances{note}",
        len(every),
        "every instance with a two-step row (no result and target not met count as not at 100 %)",
    )


def paper_claims(rows: Sequence[dict]) -> list[ClaimFigure]:
    """The paper's claims (section "Large Scale Simulations") as measured on ``rows``.

    Parameters
    ----------
    rows
        Result rows as read back from ``sim.csv`` (strings).

    Returns
    -------
    list of ClaimFigure
        Per claim, one figure per size, claims in the paper's order.
    """
    sizes = sizes_of(rows)
    figures = [_steiner_claim(rows, s) for s in sizes]
    figures += [_ratio_claim(rows, s) for s in sizes]
    reductions = [_reduction_claims(rows, s) for s in sizes]
    for k in range(2 * len(REDUCTIONS)):
        figures += [per_size[k] for per_size in reductions]
    return figures + [_full_claim(rows, s) for s in sizes]
