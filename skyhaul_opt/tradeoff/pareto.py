"""The relays-vs-lambda trade-off: the best verified ``lambda`` a method finds per relay count.

For a method that minimizes relays at a target (two-step, air-part, maxcap, lns), the curve runs
from 0 relays up to the count its own solve at ``lambda = 1`` needs (``N``). The point at ``N``
is that solve; below it, each relay budget ``b`` takes the highest target at which the method's
configuration has at most ``b`` relays, by bisection on the target
(:func:`~skyhaul_opt.heuristics.best_lambda.highest_reachable`); the runs at one target are made
once and shared by every budget. At ``b = 0`` MinDrone gives the point (the best GS yaw without
relays, exact for that count). With ``milp`` each budget is the MILP's own fixed-budget variant
(maximize ``lambda``), and MinDrone competes at 0; a point whose status is optimal is the proven
best on the MILP's grid.

Every configuration is verified (:func:`skyhaul_opt.solve`), and the curve records the
verifier's ``lambda``. A configuration with fewer relays also fits a larger budget, so each point
is the best of its own run and the points below it (on a tie, the one with fewer relays): the
curve is monotone by construction, and a point carried from a smaller budget says so. At 0 relays
only MinDrone runs for the heuristics (it is exact there); the MILP runs too. The work is bounded
by the runs: at most ``N`` budget runs, or ``N x log2(1 / PARETO_TOLERANCE)`` bisection runs, each
bounded as the method's own (its time limit applies to each).

The knee is the point farthest above the chord from the first point to the last (axes scaled
to ``[0, 1]``): past it, each relay buys less.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, cast

from skyhaul_opt.configuration.model import Configuration
from skyhaul_opt.errors import InputError, NoSolutionError, SkyhaulError, TargetNotMetError
from skyhaul_opt.heuristics.best_lambda import highest_reachable
from skyhaul_opt.heuristics.clock import RunClock
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.logs import PROGRESS
from skyhaul_opt.solving import solve

#: Width of the final bracket of the bisection on the target.
PARETO_TOLERANCE = 1e-2
#: Methods the curve takes: they minimize relays at a target, or (milp) have a budget variant.
PARETO_METHODS = ("two-step", "air-part", "maxcap", "lns", "milp")


@dataclass(frozen=True)
class ParetoPoint:
    """The best configuration found with at most ``budget`` relays."""

    budget: int
    relays: int | None  # of the configuration (at most the budget); None: nothing found
    lam: float  # the verifier's lambda of it (0 when nothing)
    source: str  # the run that found it, or "carried from N" (a smaller budget's)
    proven: bool  # the MILP proved it best on its grid
    configuration: Configuration | None


@dataclass(frozen=True)
class ParetoCurve:
    """Points for budgets ``0..N`` and the knee's index (``None`` with fewer than 3 points)."""

    method: str
    points: tuple[ParetoPoint, ...]
    knee: int | None

    def rows(self) -> list[dict[str, Any]]:
        """One dict per point, for the CSV."""
        return [
            {
                "budget": p.budget,
                "relays": p.relays,
                "lambda": round(p.lam, 6),
                "source": p.source,
                "proven_on_grid": p.proven,
                "knee": k == self.knee,
            }
            for k, p in enumerate(self.points)
        ]


def knee_index(lams: list[float]) -> int | None:
    """Index of the point farthest above the chord from the first to the last point."""
    if len(lams) < 3 or lams[-1] <= lams[0]:
        return None
    last = len(lams) - 1
    span = lams[-1] - lams[0]
    above = [(lam - lams[0]) / span - k / last for k, lam in enumerate(lams)]
    best = max(range(len(lams)), key=lambda k: (above[k], -k))
    return best if above[best] > 1e-9 else None


class _Runs:
    """The method's runs, each verified; runs at one target are made once."""

    def __init__(self, instance: Instance, method: str, options: dict[str, Any]) -> None:
        self.instance, self.method, self.options = instance, method, options
        self.at: dict[float, tuple[Configuration, float] | None] = {}

    def target(self, level: float) -> tuple[Configuration, float] | None:
        if level not in self.at:
            result = solve(self.instance, self.method, level, **self.options)
            # below the target there is nothing at this level (a feasible result has both)
            self.at[level] = (
                cast("tuple[Configuration, float]", (result.configuration, result.lam))
                if result.feasible
                else None
            )
        return self.at[level]

    def within(self, budget: int) -> tuple[float, tuple[Configuration, float]] | None:
        """The highest target whose configuration has at most ``budget`` relays (bisection)."""

        def fits(level: float):
            found = self.target(level)
            return found if found is not None and found[0].relay_count <= budget else None

        return highest_reachable(fits, 1.0, RunClock(), PARETO_TOLERANCE)

    def budget(self, budget: int) -> tuple[Configuration, float, bool] | None:
        """The MILP's fixed-budget variant (maximize lambda with at most ``budget`` relays)."""
        result = solve(self.instance, self.method, None, **{**self.options, "budget": budget})
        if not result.feasible:
            return None
        assert result.configuration is not None and result.lam is not None  # feasible
        return result.configuration, result.lam, result.statistics.record.get("status") == "optimal"


def pareto_curve(
    instance: Instance,
    method: str,
    options: dict[str, Any] | None = None,
    progress: Callable[[str], None] | None = None,
) -> ParetoCurve:
    """The best verified ``lambda`` per relay budget, from 0 to what ``lambda = 1`` needs.

    Parameters
    ----------
    instance
        The instance.
    method
        One of :data:`PARETO_METHODS`.
    options
        Keyword arguments of :func:`skyhaul_opt.solve` for every run: the method's ``params``
        or parameters by name (e.g. its time limit, which bounds each run), ``limits``, and
        the ``progress`` and ``log`` hooks.
    progress
        Called with one line per point (``None``: the ``skyhaul_opt.progress`` logger).

    Returns
    -------
    ParetoCurve
        Points for budgets ``0..N``; the point at ``N`` is the method's own solve at
        ``lambda = 1`` (or, for the heuristics, its best configuration below, when it does not
        reach 1), unless a smaller budget verified a higher ``lambda`` (then carried).

    Raises
    ------
    NoSolutionError
        When the method finds no configuration at all.
    """
    if method not in PARETO_METHODS:
        raise InputError(
            "<argument>", "method", f"the relays-vs-lambda curve takes {', '.join(PARETO_METHODS)}"
        )
    options = dict(options or {})
    progress = progress or PROGRESS.info
    runs = _Runs(instance, method, options)
    top_relays, top = _top(instance, method, options)
    found: list[tuple[Configuration, float, str, bool] | None] = []
    for budget in range(top_relays):
        candidates: list[tuple[Configuration, float, str, bool]] = []
        if budget == 0:
            # MinDrone is exact without relays (only the GS yaw is free); the MILP may prove it
            with contextlib.suppress(SkyhaulError):
                drone = solve(instance, "min-drone", 0.0)
                if drone.feasible:
                    assert drone.configuration is not None and drone.lam is not None
                    candidates.append((drone.configuration, drone.lam, "min-drone", False))
        if method == "milp":
            own = runs.budget(budget)
            if own is not None:
                candidates.append((own[0], own[1], f"milp --budget {budget}", own[2]))
        elif budget > 0:
            best = runs.within(budget)
            if best is not None:
                level, (configuration, lam) = best
                candidates.append((configuration, lam, f"{method} at lambda {level:.4f}", False))
        found.append(max(candidates, key=lambda c: c[1]) if candidates else None)
        lam = found[-1][1] if found[-1] else 0.0
        progress(f"pareto: {budget} relays: lambda {lam:.4f} ({budget + 1}/{top_relays + 1})")
    found.append(top)
    progress(f"pareto: {top_relays} relays: lambda {top[1]:.4f} (the method's own solve)")
    return _monotone(method, found)


def _top(instance, method, options):
    """The method's own solve at lambda 1 (or its best below): relays and the point."""
    result = solve(instance, method, 1.0, **options)
    if result.solution is None or result.report is None:
        if result.error is not None and not isinstance(result.error, TargetNotMetError):
            raise result.error
        raise NoSolutionError(result.message)
    solution = result.solution
    proven = solution.statistics.get("status") == "optimal"
    configuration = solution.configuration
    source = f"{method} at lambda {solution.target_lambda:.4g}"
    return configuration.relay_count, (configuration, result.report.lam, source, proven)


def _monotone(method: str, found) -> ParetoCurve:
    points: list[ParetoPoint] = []
    best = None  # (budget, point data) of the best so far
    for budget, item in enumerate(found):
        # a higher lambda, or the same with no more relays, replaces what smaller budgets had
        if item is not None and (
            best is None
            or item[1] > best[1][1] + 1e-12
            or (item[1] >= best[1][1] - 1e-12 and item[0].relay_count <= best[1][0].relay_count)
        ):
            best = (budget, item)
            configuration, lam, source, proven = item
        elif best is not None:
            configuration, lam, _, _ = best[1]
            source, proven = f"carried from {best[0]}", False
        else:
            points.append(ParetoPoint(budget, None, 0.0, "nothing found", False, None))
            continue
        relays = configuration.relay_count
        points.append(ParetoPoint(budget, relays, lam, source, proven, configuration))
    return ParetoCurve(method, tuple(points), knee_index([p.lam for p in points]))
