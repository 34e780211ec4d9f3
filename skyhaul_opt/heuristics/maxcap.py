"""MaxCap: every session's relay chain sized in isolation, for full satisfaction.

The paper's baseline (section "Large Scale Simulations"): "MaxCap optimizes for capacity, to
provide 100% traffic satisfaction to each application UAV, without optimizing the number of
relay UAVs employed. Here, the Relay UAV deployment is optimized for each application UAV in
isolation, while accounting for other application UAVs that are sharing the same radio of the
GS UAV."

Our reading (docs/heuristics.md): the GS takes the yaw that best serves the applications'
bearings (:func:`capacity_yaw`), so nothing is optimized for relays; in each GS sector the
radio's time is split in proportion to the sessions' demands, so that every session "accounts
for" the others by needing a first hop that carries the whole sector's demand; each chain takes
the fewest hops that do so. When the proportional split cannot carry a sector, that sector
takes Init_Deploy's split, and when that yaw gives no verified configuration the GS yaw search
of the radial step is used, so that MaxCap reaches ``lambda = 1`` wherever Air-Part does.
No relay is shared between sessions. With an unlimited GS every session has its own GS radio
and MaxCap coincides with Air-Part.

Like two-step, the run's size is estimated and refused beyond the work limits before any
work, and the yaw search stops at ``time_limit`` with the best verified configuration.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from skyhaul_opt.bounds import gs_capacity_bound
from skyhaul_opt.configuration.model import Configuration, SolverOutput
from skyhaul_opt.errors import NoSolutionError, TargetNotMetError
from skyhaul_opt.heuristics.best_lambda import highest_reachable
from skyhaul_opt.heuristics.chains import realize
from skyhaul_opt.heuristics.clock import STOPPED, RunClock
from skyhaul_opt.heuristics.radial import sectors_at, yaw_candidates
from skyhaul_opt.heuristics.sector_planner import ChainPlan, SectorPlanner
from skyhaul_opt.heuristics.solve_orient import solve_orient
from skyhaul_opt.heuristics.zigzag import half_turn
from skyhaul_opt.instance.model import Application, Instance
from skyhaul_opt.workload import DEFAULT_LIMITS, WorkLimits, check_chain_method

SHORT_M = 50.0


def _proportional(sector: SectorPlanner) -> list[ChainPlan] | None:
    """Fewest hops with first hops carrying the whole sector's demand (share T_k / sum T)."""
    total = float(sector.loads.sum())
    shortest = max(sector.instance.flight.safety_distance, 1.0)
    plans = []
    for k, app in enumerate(sector.apps):
        # fewer hops cannot have a first hop within reach of the sector's demand
        reach = float(sector.instance.profile.max_range(total))
        if not (math.isfinite(reach) and reach > 0):
            return None
        start = max(1, math.ceil(min(app.radius / reach, 1e15) * (1 - 1e-9)) - 1)
        plan = ChainPlan(start, sector.side(app))
        limit = max(2, math.ceil(app.radius / shortest))
        while True:
            length, alpha = sector.first_hop(app, plan)
            capacity = float(sector.instance.profile.capacity(length, alpha, 0.0))
            if capacity >= total * (1 - 1e-12) and sector.interior_ok(k, plan):
                break
            if plan.hops >= limit:
                return None
            plan = ChainPlan(plan.hops + 1, plan.side)
        plans.append(plan)
    return plans


def maxcap_plans(instance: Instance, yaw: float, target: float) -> dict[str, ChainPlan] | None:
    """MaxCap's chain plans at one GS yaw."""
    delta = half_turn(instance.relay_radios)
    sector_of = sectors_at(instance, yaw)
    groups: dict[int, list[Application]] = {}
    for app in instance.applications:
        groups.setdefault(sector_of[app.id], []).append(app)
    plans: dict[str, ChainPlan] = {}
    layout = instance.ground_station
    for radio, apps in sorted(groups.items()):
        if radio < 0:  # unlimited GS: each application alone on its own radio
            for app in apps:
                found = SectorPlanner(instance, [app], None, target, delta).plan()
                if found is None:
                    return None
                plans[app.id] = found[0]
            continue
        sector = SectorPlanner(instance, apps, yaw + layout.offsets_array[radio], target, delta)
        found = _proportional(sector) or sector.plan()
        if found is None:
            return None
        plans.update({a.id: p for a, p in zip(apps, found, strict=True)})
    return plans


def capacity_yaw(instance: Instance) -> float:
    """The GS yaw that best serves the applications' bearings (Solve_Orient at the GS).

    The applications are placed at a short distance along their bearings, so that the yaw
    depends on the angles and the demands only (MinDrone's yaw is undefined when the
    applications are out of direct reach).
    """
    bearings = np.array([a.theta for a in instance.applications])
    near = SHORT_M * np.column_stack([np.cos(bearings), np.sin(bearings)])
    loads = np.array([instance.app_load(a.id) for a in instance.applications])
    return solve_orient(
        (0.0, 0.0), instance.ground_station, near, np.zeros(len(near)), loads, instance.profile
    ).yaw


def solve_maxcap(
    instance: Instance,
    target_lambda: float = 1.0,
    yaw_step_deg: float = 1.0,
    time_limit: float | None = None,
    progress: Callable[[str], None] | None = None,
    limits: WorkLimits = DEFAULT_LIMITS,
) -> SolverOutput:
    """Run the MaxCap baseline.

    Parameters
    ----------
    instance
        The instance.
    target_lambda
        The satisfaction every session must reach.
    yaw_step_deg
        Spacing of the uniform part of the GS yaw search (when the capacity yaw fails).
    time_limit
        Seconds; the yaw search stops at the limit with the best verified configuration.
    progress
        Called with a short line every few seconds on long runs.
    limits
        Work limits checked before any work.

    Raises
    ------
    TargetNotMetError
        When no GS yaw gives chains that reach the target: it carries MaxCap's configuration
        at the highest target reached (:mod:`.best_lambda`).
    NoSolutionError
        When no GS yaw gives a verified configuration (in the time allowed).
    WorkLimitError
        When the run's estimated size exceeds ``limits``.
    """
    turn = half_turn(instance.relay_radios)
    check_chain_method(instance, "maxcap", target_lambda, yaw_step_deg, turn, limits)
    clock = RunClock(time_limit, progress)
    parameters = {"yaw_step_deg": yaw_step_deg, "time_limit": time_limit}
    found = _maxcap_at(instance, target_lambda, yaw_step_deg, clock)
    if found is not None:
        return SolverOutput(found[0], parameters, found[1])
    within = f" within the time limit of {time_limit:g} s" if clock.stopped else ""
    message = (
        f"{instance.source}: maxcap: no GS yaw gives chains that reach lambda"
        f" {target_lambda:g}{within}"
    )

    def reachable(level: float):
        return _maxcap_at(instance, level, yaw_step_deg, clock, first=True)

    high = min(target_lambda, gs_capacity_bound(instance).lam)
    below = highest_reachable(reachable, high, clock)
    found = None if below is None else _maxcap_at(instance, below[0], yaw_step_deg, clock)
    if found is None:
        raise NoSolutionError(message)
    configuration, statistics = found
    assert below is not None  # found is None when below is
    statistics.update(target_met=False, reached_target=below[0])
    raise TargetNotMetError(message, SolverOutput(configuration, parameters, statistics))


def _maxcap_at(
    instance: Instance, target: float, yaw_step_deg: float, clock: RunClock, first: bool = False
) -> tuple[Configuration, dict] | None:
    """MaxCap's configuration at one target: the capacity yaw, else the best yaw searched."""
    yaw = capacity_yaw(instance)
    plans = maxcap_plans(instance, yaw, target)
    realized = None if plans is None else realize(instance, yaw, plans, target)
    if realized is not None:
        return realized[0], {"gs_yaw_deg": math.degrees(yaw), "gs_yaw_searched": False}
    # the capacity-oriented yaw cannot serve every sector: take the best yaw of the search
    best = None
    yaws = [float(y) for y in yaw_candidates(instance, yaw_step_deg)]
    for k, yaw in enumerate(yaws):
        if best is not None and (first or clock.expired()):
            break
        if clock.due():
            found = "none yet" if best is None else f"{best[0].relay_count} relays"
            clock.report(f"maxcap: GS yaw {k}/{len(yaws)}, best {found}")
        plans = maxcap_plans(instance, yaw, target)
        realized = None if plans is None else realize(instance, yaw, plans, target)
        if realized is not None and (best is None or realized[0].relay_count < best[0].relay_count):
            best = (realized[0], yaw)
    if best is None:
        return None
    statistics: dict[str, Any] = {"gs_yaw_deg": math.degrees(best[1]), "gs_yaw_searched": True}
    if clock.stopped:
        statistics["stopped"] = STOPPED
    return best[0], statistics
