"""The figures of ``skyhaul bench sim``: outcomes, reachability and paired relays per size.

A row's ``status`` is ``ok`` (the method reached ``lambda = 1``; Steiner-MST runs without a
target, so every verified Steiner-MST row is ``ok``), ``target not met`` (the method could not
reach ``lambda = 1``; the row carries its best verified configuration at a lower ``lambda``),
or no result (``no solution``, ``infeasible``, ``error (...)``). Its ``bound`` is the instance's
GS capacity bound on ``lambda`` (:func:`skyhaul_opt.bounds.gs_capacity_bound`): below 1 it
proves ``lambda = 1`` unreachable; results made before that column have none (unknown).

The figures are public functions (:func:`method_outcomes`, :func:`reachability`,
:func:`paired_relays`; the paper's claims are in :mod:`.sim_claims`) so that every report
(:mod:`.sim_report`, :mod:`.sim_readings`) takes the same arithmetic over the same rows.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

from skyhaul_opt.benchmarking.summary import fmt, mean, median, number, values

CHAIN_METHODS = ("maxcap", "air-part", "two-step")
"""The methods run at the target ``lambda = 1`` (Steiner-MST has no target)."""
VERIFIED = ("ok", "target not met")
"""The statuses of rows that carry a verified configuration."""
LAMBDA_TOLERANCE = 1e-6
"""Two lambdas this close are equal; a lambda this close to 1 is 1."""
BOUND_TOLERANCE = 1e-9
"""A bound below ``1 - BOUND_TOLERANCE`` proves ``lambda = 1`` unreachable."""
OPTIONAL_FIELDS = ("bound",)
"""Columns of ``sim.csv`` that older results lack (their bound is unknown)."""


def rows_of(rows: Sequence[dict], method: str, size: int, statuses=("ok",)) -> list[dict]:
    """The rows of ``method`` at ``size`` applications with one of ``statuses`` (None: all)."""
    return [
        r
        for r in rows
        if r["method"] == method
        and int(r["apps"]) == size
        and (statuses is None or r["status"] in statuses)
    ]


def sizes_of(rows: Sequence[dict]) -> list[int]:
    """The application counts the rows cover, in order."""
    return sorted({int(r["apps"]) for r in rows})


def by_instance(rows: Sequence[dict], size: int) -> dict[str, list[dict]]:
    """The rows of instances with ``size`` applications, grouped by instance."""
    found: dict[str, list[dict]] = {}
    for r in rows:
        if int(r["apps"]) == size:
            found.setdefault(r["instance"], []).append(r)
    return found


def percent(value: float | None, digits: int = 1) -> str:
    """A fraction already in percent as text (``-`` when missing)."""
    return f"{fmt(value, digits)} %" if value is not None else "-"


@dataclass(frozen=True)
class Outcomes:
    """How one method fared on the instances of one size.

    Attributes
    ----------
    instances
        Rows of the method at that size (one per instance).
    ok
        Rows that reached ``lambda = 1`` (Steiner-MST: every verified row).
    not_met_lambdas
        The best verified ``lambda`` of each ``target not met`` row.
    no_result
        The other rows, counted by status (``no solution``, ``infeasible``, ``error (...)``).
    """

    instances: int
    ok: int
    not_met_lambdas: tuple[float, ...]
    no_result: dict[str, int]

    @property
    def not_met(self) -> int:
        """Rows that could not reach ``lambda = 1`` but carry a configuration."""
        return len(self.not_met_lambdas)

    @property
    def no_results(self) -> int:
        """Rows without a verified configuration."""
        return sum(self.no_result.values())

    @property
    def median_not_met(self) -> float | None:
        """Median best ``lambda`` of the ``target not met`` rows (``None`` when there is none)."""
        return median(self.not_met_lambdas)

    @property
    def min_not_met(self) -> float | None:
        """Smallest best ``lambda`` of the ``target not met`` rows."""
        return min(self.not_met_lambdas) if self.not_met_lambdas else None


def method_outcomes(rows: Sequence[dict], method: str, size: int) -> Outcomes:
    """Count ``method``'s outcomes at ``size`` applications.

    Parameters
    ----------
    rows
        Result rows as read back from ``sim.csv`` (strings).
    method, size
        Which method, and the number of applications.

    Returns
    -------
    Outcomes
        ok, target not met (with their best lambdas) and no-result counts.
    """
    mine = rows_of(rows, method, size, None)
    lambdas = values([r for r in mine if r["status"] == "target not met"], "lambda")
    others = Counter(r["status"] for r in mine if r["status"] not in VERIFIED)
    ok = sum(1 for r in mine if r["status"] == "ok")
    return Outcomes(len(mine), ok, tuple(lambdas), dict(sorted(others.items())))


@dataclass(frozen=True)
class Reachability:
    """Whether ``lambda = 1`` was reached, proven unreachable or not found, on one size.

    Attributes
    ----------
    instances
        Instances of that size with results.
    bound_known
        Instances whose rows carry a GS capacity bound (``inf`` counts as known).
    proven_unreachable
        Instances whose bound is below 1: no configuration reaches ``lambda = 1``.
    reached
        Instances where at least one chain method (MaxCap, Air-Part, two-step) reached it.
    not_found
        Instances where no chain method reached ``lambda = 1`` and it is not proven
        unreachable (the bound is at least 1, or unknown).
    above_bound
        Verified rows whose ``lambda`` exceeds their instance's bound (a bug if not 0).
    """

    instances: int
    bound_known: int
    proven_unreachable: int
    reached: int
    not_found: int
    above_bound: int


def instance_bound(rows: Sequence[dict]) -> float | None:
    """The GS capacity bound of an instance's rows (``None``: no row records one)."""
    for r in rows:
        bound = number(r.get("bound"))
        if bound is not None:
            return bound
    return None


def proven_unreachable(bound: float | None) -> bool:
    """Whether a GS capacity bound proves ``lambda = 1`` unreachable (``None``: unknown)."""
    return bound is not None and bound < 1 - BOUND_TOLERANCE


def _above_bound(row: dict) -> bool:
    lam, bound = number(row["lambda"]), number(row.get("bound"))
    if row["status"] not in VERIFIED or lam is None or bound is None or math.isinf(bound):
        return False
    return lam > bound + BOUND_TOLERANCE * max(1.0, bound)


def reachability(rows: Sequence[dict], size: int) -> Reachability:
    """Per instance of ``size`` applications: reached, proven unreachable or not found.

    Parameters
    ----------
    rows
        Result rows (strings); a missing or empty ``bound`` is unknown.
    size
        The number of applications.

    Returns
    -------
    Reachability
        The counts.
    """
    known = proven = reached = not_found = above = 0
    for mine in by_instance(rows, size).values():
        bound = instance_bound(mine)
        known += bound is not None
        proven += proven_unreachable(bound)
        hit = any(r["method"] in CHAIN_METHODS and r["status"] == "ok" for r in mine)
        reached += hit
        not_found += not hit and not proven_unreachable(bound)
        above += sum(1 for r in mine if _above_bound(r))
    return Reachability(len(by_instance(rows, size)), known, proven, reached, not_found, above)


@dataclass(frozen=True)
class Pairing:
    """Relays of a method against another's, on the instances where both served alike.

    Attributes
    ----------
    pairs
        ``(relays of better, relays of worse)`` per paired instance.
    unequal
        Instances where both returned a verified configuration at different lambdas (not
        compared); 0 for the pairing at ``lambda = 1``.
    """

    pairs: tuple[tuple[float, float], ...]
    unequal: int = 0

    @property
    def n(self) -> int:
        """Paired instances."""
        return len(self.pairs)

    @property
    def reductions(self) -> list[float]:
        """Per paired instance, ``1 - better / worse`` in % (left out where worse has none)."""
        return [100.0 * (1.0 - b / w) for b, w in self.pairs if w > 0]

    @property
    def median_reduction(self) -> float | None:
        """Median per-instance reduction (%)."""
        return median(self.reductions)

    @property
    def of_means(self) -> float | None:
        """``1 - mean(better) / mean(worse)`` over the paired instances (%)."""
        low, high = mean([b for b, _ in self.pairs]), mean([w for _, w in self.pairs])
        return None if not high or low is None else 100.0 * (1.0 - low / high)


def paired_relays(
    rows: Sequence[dict], better: str, worse: str, size: int, at_one: bool = True
) -> Pairing:
    """Pair ``better``'s relays with ``worse``'s per instance of ``size`` applications.

    Parameters
    ----------
    rows
        Result rows (strings).
    better, worse
        The method expected to use fewer relays, and the one it is set against.
    size
        The number of applications.
    at_one
        Pair the instances where both reached ``lambda = 1``; otherwise every instance where
        both returned a verified configuration and their lambdas agree within
        :data:`LAMBDA_TOLERANCE` (the others are counted in ``unequal``).

    Returns
    -------
    Pairing
        The relay pairs.
    """
    statuses = ("ok",) if at_one else VERIFIED
    found: dict[str, dict[str, dict]] = {}
    for method in (better, worse):
        for r in rows_of(rows, method, size, statuses):
            found.setdefault(r["instance"], {})[method] = r
    pairs, unequal = [], 0
    for both in found.values():
        if len(both) < 2:
            continue
        low, high = both[better], both[worse]
        if abs(float(low["lambda"]) - float(high["lambda"])) > LAMBDA_TOLERANCE:
            unequal += 1
            continue
        pairs.append((float(low["relays"]), float(high["relays"])))
    return Pairing(tuple(pairs), unequal)
