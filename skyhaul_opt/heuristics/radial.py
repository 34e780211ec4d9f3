"""The radial step of SkyHaul (Alg. 1, lines 1-13): one relay chain per session, GS yaw search.

For a GS yaw ``phi`` the applications fall into the GS sectors; in each sector Init_Deploy
(:mod:`.init_deploy`) sizes every session's chain so that their first hops share the sector's
GS radio, and the relaxation is rounded up to whole hops. Chains are straight for relays with
opposite radios and zig-zag otherwise (:mod:`.zigzag`), so that relay links sit on boresights.
The yaw is searched over ``[0, period)``: every alignment of a GS boresight with an
application or the first relay of its chain, the midpoint of every interval between sector
changes, and a uniform grid (``yaw_step_deg``). Candidates are planned in order of a lower
bound on their relays (each session alone on its GS radio) until the bound exceeds the best
count found; the yaw with the fewest verified relays wins, ties going to the higher verified
``lambda``, then the smaller yaw. The chains are built, verified and repaired in :mod:`.chains`.

References
----------
R. K. Sheshadri et al., "SkyHaul", section "SkyHaul Design", radial optimization.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from skyhaul_opt.configuration.model import Configuration
from skyhaul_opt.geometry import sector_boundaries, serving_radio
from skyhaul_opt.heuristics.chains import realize
from skyhaul_opt.heuristics.clock import STOPPED, RunClock
from skyhaul_opt.heuristics.gs_yaw_search import YawOutcome, cached_search
from skyhaul_opt.heuristics.sector_balance import (
    PEAK_SKIP,
    chain_options,
    peak_estimate,
    plans_from,
)
from skyhaul_opt.heuristics.sector_planner import ChainPlan, SectorPlanner
from skyhaul_opt.heuristics.zigzag import (
    half_turn,
)
from skyhaul_opt.instance.model import Application, Instance
from skyhaul_opt.margins import keeps_margins, off_crossings


@dataclass
class RadialResult:
    """The radial step's configuration and how it was built."""

    configuration: Configuration
    gs_yaw: float
    plans: dict[str, ChainPlan]
    sector: dict[str, int]
    lam: float
    candidates: int
    stopped: str | None = None
    balanced: bool = False  # found only with sessions balanced across GS sectors

    @property
    def relays(self) -> int:
        """Relays deployed."""
        return self.configuration.relay_count


def yaw_candidates(instance: Instance, step_deg: float) -> np.ndarray:
    """GS yaws to try: alignments, midpoints between sector changes, and a uniform grid.

    An alignment puts a GS boresight exactly on an application or on the first relay of its
    chain (``theta +- delta``); a sector change is where one of them crosses a sector
    boundary, and every interval between consecutive changes gets its midpoint. The changes
    themselves put a first hop on a boundary, the worst place, and are not tried.
    """
    layout = instance.ground_station
    if layout.unlimited:
        return np.zeros(1)
    period = layout.period
    delta = half_turn(instance.relay_radios)
    bearings = np.array(
        [[a.theta, a.theta + delta, a.theta - delta] for a in instance.applications]
    ).ravel()
    aligned = np.mod(bearings[:, None] - layout.offsets_array[None, :], period).ravel()
    boundaries = sector_boundaries(layout.offsets_array)
    changes = np.unique(np.mod(bearings[:, None] - boundaries[None, :], period).ravel())
    middles = 0.5 * (changes + np.append(changes[1:], changes[0] + period))
    grid = np.arange(0.0, period, math.radians(step_deg)) if step_deg > 0 else np.zeros(0)
    found = np.unique(np.round(np.concatenate([aligned, middles, grid]) % period, 12))
    return off_crossings(found, changes, period)  # no GS yaw on a sector edge (margins.py)


def relays_lower_bound(instance: Instance, yaw: float, target: float) -> int:
    """Relays the sessions need at this GS yaw even if each had its GS radio to itself.

    Sharing a radio only shortens first hops, so this bounds the radial step's count from
    below and lets the yaw search skip yaws that cannot beat the best one found.
    """
    delta = half_turn(instance.relay_radios)
    sector = sectors_at(instance, yaw)
    layout = instance.ground_station
    total = 0
    for app in instance.applications:
        radio = sector[app.id]
        boresight = None if radio < 0 else yaw + float(layout.offsets_array[radio])
        planner = SectorPlanner(instance, [app], boresight, target, delta)
        reach = float(planner.reach[0])
        if not (math.isfinite(reach) and reach > 0):
            return 10**9
        side = planner.side(app)
        # no chain of fewer hops has a first hop within reach (each hop is >= r / hops)
        hops = max(1, math.ceil(min(app.radius / reach, 1e15) * (1 - 1e-9)) - 1)
        limit = max(2, math.ceil(app.radius / max(instance.flight.safety_distance, 1.0)))
        while hops <= limit:
            plan = ChainPlan(hops, side)
            length, alpha = planner.first_hop(app, plan)
            capacity = float(instance.profile.capacity(length, alpha, 0.0))
            if capacity >= planner.loads[0] * (1 - 1e-12) and planner.interior_ok(0, plan):
                break
            hops += 1
        total += hops - 1
    return total


def sectors_at(instance: Instance, yaw: float) -> dict[str, int]:
    """GS radio serving each application at this GS yaw (-1: its own, unlimited)."""
    layout = instance.ground_station
    if layout.unlimited:
        return {a.id: -1 for a in instance.applications}
    radio, _ = serving_radio(
        np.array([a.theta for a in instance.applications]), yaw, layout.offsets_array
    )
    return {a.id: int(r) for a, r in zip(instance.applications, radio, strict=True)}


def plan_at(
    instance: Instance,
    yaw: float,
    target: float,
    memo: bool = True,
    budget: int | None = None,
    floors: dict[int, float] | None = None,
) -> tuple[dict, dict] | None:
    """Chain plans of all sessions at one GS yaw, or ``None`` when a sector cannot be served.

    With a ``budget`` of relays and ``floors``, a lower bound on each GS radio's relays,
    planning also stops with ``None`` as soon as the sectors planned so far and the floors of
    the others need more than the budget (the whole plan would, so a caller that gives up
    plans beyond its budget loses nothing).
    """
    delta = half_turn(instance.relay_radios)
    sector = sectors_at(instance, yaw)
    layout = instance.ground_station
    plans: dict[str, ChainPlan] = {}
    groups: dict[int, list[Application]] = {}
    for app in instance.applications:
        groups.setdefault(sector[app.id], []).append(app)
    floors = floors or {}
    ahead = sum(floors.get(r, 0.0) for r in groups)
    planned = 0
    found: dict[int, list[ChainPlan]] = {}
    # the sectors are planned independently: with a budget, the most loaded (by its floor)
    # first, so that a plan over budget is given up soonest; the plans keep radio order
    order = sorted(groups, key=lambda r: (-floors.get(r, 0.0), r) if budget is not None else r)
    for radio in order:
        apps = groups[radio]
        if radio < 0:  # unlimited GS: every chain on its own aligned radio
            found[radio] = []
            for app in apps:
                single = SectorPlanner(instance, [app], None, target, delta).plan()
                if single is None:
                    return None
                found[radio].append(single[0])
            continue
        boresight = yaw + float(layout.offsets_array[radio])
        chains = SectorPlanner(instance, apps, boresight, target, delta, memo).plan()
        if chains is None:
            return None
        found[radio] = chains
        if budget is not None:
            planned += sum(p.relays for p in chains)
            ahead -= floors.get(radio, 0.0)
            if planned + ahead > budget:
                return None
    for radio in sorted(groups):
        plans.update({a.id: p for a, p in zip(groups[radio], found[radio], strict=True)})
    return plans, sector


def evaluate_yaw(
    instance: Instance,
    yaw: float,
    target: float,
    best_count: int | None,
    planner: Callable[[Instance, float, float], tuple[dict, dict] | None] = plan_at,
) -> YawOutcome | None:
    """Plan, realize and verify one GS yaw; ``None`` when it yields no configuration.

    A plan that needs more relays than ``best_count`` is given up before it is realized (the
    repairs only add relays). ``planner`` gives the chain plans and the radio of each
    application at a yaw: :func:`plan_at` (the default), or the balanced plans of
    :func:`~skyhaul_opt.heuristics.sector_balance.balanced_plan_at`.
    """
    planned = planner(instance, yaw, target)
    if planned is None:
        return None
    plans, sector = planned
    if best_count is not None and sum(p.relays for p in plans.values()) > best_count:
        return None
    realized = realize(instance, yaw, plans, target)
    if realized is None or not keeps_margins(instance, realized[0]):
        return None
    configuration, final_plans, report = realized
    key = (configuration.relay_count, -report.lam, yaw)
    return YawOutcome(key, (configuration, final_plans, sector, report.lam))


def exhaustive_search(
    instance: Instance, yaws: list[float], target: float, clock: RunClock
) -> tuple[YawOutcome | None, int]:
    """Every yaw in the order of its single-session bound: the search before the cache.

    Kept reachable (``radial_step(..., search="exhaustive")``) so that the benchmark measures
    the cached search against it side by side; both return the same configuration.
    """
    bounds = []
    for k, yaw in enumerate(yaws):
        if clock.expired():
            break
        bounds.append((relays_lower_bound(instance, yaw, target), yaw))
        if clock.due():
            clock.report(f"radial: relay bounds of GS yaws {k + 1}/{len(yaws)}")
    # yaws left without a bound at the time limit follow, tried only while none has worked
    order = sorted(bounds) + [(-1, yaw) for yaw in yaws[len(bounds) :]]
    best: YawOutcome | None = None
    evaluated = 0
    for bound, yaw in order:
        if best is not None and bound > best.key[0]:
            break  # no later yaw can use fewer relays than the best one found
        if best is not None and clock.expired():
            break
        if clock.due():
            found = "none yet" if best is None else f"{best.key[0]} relays"
            clock.report(f"radial: GS yaw {evaluated}/{len(order)} planned, best {found}")
        outcome = evaluate_yaw(
            instance, yaw, target, None if best is None else best.key[0], _plan_unmemoized
        )
        evaluated += 1
        if outcome is not None and (best is None or outcome.key < best.key):
            best = outcome
    return best, evaluated


def _plan_unmemoized(instance: Instance, yaw: float, target: float):
    # the planner as it was before the share memo: the benchmark's reference
    return plan_at(instance, yaw, target, memo=False)


def balanced_search(
    instance: Instance, yaws: list[float], target: float, clock: RunClock, first: bool = False
) -> YawOutcome | None:
    """Yaws with balanced plans (:mod:`.sector_balance`): when no yaw works without.

    No sector bound holds once sessions move between sectors: yaws are taken in the order of
    their estimated peak radio load, those beyond :data:`~.sector_balance.PEAK_SKIP` are
    skipped, and every other one is planned (until the first verified one, with ``first``).
    """
    radios = len(instance.ground_station.offsets_array)
    ranked = []
    for yaw in yaws:
        options = chain_options(instance, yaw, target)
        if options is None:
            return None  # a session without a safe range: no yaw changes that
        peak = peak_estimate(options, radios)
        if peak <= PEAK_SKIP:
            ranked.append((peak, yaw, options))
    ranked.sort(key=lambda item: item[:2])
    best: YawOutcome | None = None
    for k, (_, yaw, options) in enumerate(ranked):
        if best is not None and clock.expired():
            break
        if clock.due():
            found = "none yet" if best is None else f"{best.key[0]} relays"
            clock.report(f"radial: balanced GS yaw {k}/{len(ranked)}, best {found}")
        count = None if best is None else best.key[0]

        def balanced(instance: Instance, yaw: float, target: float, options=options):
            return plans_from(instance, options)

        outcome = evaluate_yaw(instance, yaw, target, count, balanced)
        if outcome is not None and (best is None or outcome.key < best.key):
            best = outcome
            if first:
                break
    return best


SEARCHES = ("cached", "exhaustive")


def radial_step(
    instance: Instance,
    target: float = 1.0,
    yaw_step_deg: float = 1.0,
    clock: RunClock | None = None,
    search: str = "cached",
    balance: bool = True,
    first: bool = False,
):
    """Run the radial step.

    Parameters
    ----------
    instance
        The instance.
    target
        The satisfaction every session must reach.
    yaw_step_deg
        Spacing of the uniform part of the GS yaw search (degrees).
    clock
        Time limit and progress lines. At the limit the search stops and keeps the best
        yaw verified so far (``stopped`` is then set); while none is verified it goes on.
    search
        ``"cached"`` (:mod:`.gs_yaw_search`, the default) or ``"exhaustive"`` (every yaw, the
        search before the cache); both return the same configuration.
    balance
        When no yaw serves every sector, search again with sessions balanced across the GS
        sectors (:mod:`.sector_balance`); ``balanced`` is then set on the result.
    first
        Stop at the first verified configuration (whether the target is reachable at all,
        as the search for the highest reachable ``lambda`` asks), not the fewest relays.

    Returns
    -------
    RadialResult or None
        ``None`` when no GS yaw gives a verified configuration (in the time allowed).
    """
    if search not in SEARCHES:
        raise ValueError(f"unknown GS yaw search {search!r} (known: {', '.join(SEARCHES)})")
    clock = clock or RunClock()
    yaws = [float(y) for y in yaw_candidates(instance, yaw_step_deg)]
    if search == "exhaustive" or instance.ground_station.unlimited:
        best, evaluated = exhaustive_search(instance, yaws, target, clock)
    else:

        def evaluate(yaw: float, best_count: int | None, floors: dict[int, float]):
            def planner(instance: Instance, yaw: float, target: float):
                return plan_at(instance, yaw, target, budget=best_count, floors=floors)

            return evaluate_yaw(instance, yaw, target, best_count, planner)

        best, stats = cached_search(instance, yaws, target, evaluate, clock, first)
        evaluated = stats.planned
    balanced = False
    if best is None and balance and not instance.ground_station.unlimited:
        best = balanced_search(instance, yaws, target, clock, first)
        evaluated += len(yaws)
        balanced = best is not None
    if best is None:
        return None
    configuration, plans, sector, lam = best.value
    stopped = STOPPED if clock.stopped else None
    return RadialResult(
        configuration, best.key[2], plans, sector, lam, evaluated, stopped, balanced
    )
