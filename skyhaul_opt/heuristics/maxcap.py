"""MaxCap: every session's relay chain sized in isolation, for full satisfaction.

The paper's baseline (section "Large Scale Simulations"): "MaxCap optimizes for capacity, to
provide 100% traffic satisfaction to each application UAV, without optimizing the number of
relay UAVs employed. Here, the Relay UAV deployment is optimized for each application UAV in
isolation, while accounting for other application UAVs that are sharing the same radio of the
GS UAV."

Our reading (docs/heuristics.md): the GS keeps the yaw that serves the applications best
directly (MinDrone's), so nothing is optimized for relays; in each GS sector the radio's time
is split in proportion to the sessions' demands, so that every session "accounts for" the
others by needing a first hop that carries the whole sector's demand; each chain then takes
the fewest hops that do so. When the proportional split cannot carry a sector, that sector
takes Init_Deploy's split, and when MinDrone's yaw gives no verified configuration the GS yaw
search of the radial step is used, so that MaxCap reaches ``lambda = 1`` wherever Air-Part does.
No relay is shared between sessions. With an unlimited GS every session has its own GS radio
and MaxCap coincides with Air-Part.
"""

from __future__ import annotations

import math

import numpy as np

from skyhaul_opt.configuration.model import SolverOutput
from skyhaul_opt.errors import NoSolutionError
from skyhaul_opt.heuristics.min_drone import solve_min_drone
from skyhaul_opt.heuristics.radial import (
    ChainPlan,
    SectorPlanner,
    realize,
    sectors_at,
    yaw_candidates,
)
from skyhaul_opt.heuristics.zigzag import half_turn
from skyhaul_opt.instance.model import Application, Instance


def _proportional(sector: SectorPlanner) -> list[ChainPlan] | None:
    """Fewest hops with first hops carrying the whole sector's demand (share T_k / sum T)."""
    total = float(sector.loads.sum())
    shortest = max(sector.instance.flight.safety_distance, 1.0)
    plans = []
    for k, app in enumerate(sector.apps):
        plan = ChainPlan(1, sector.side(app))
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


def solve_maxcap(
    instance: Instance, target_lambda: float = 1.0, yaw_step_deg: float = 1.0
) -> SolverOutput:
    """Run the MaxCap baseline.

    Raises
    ------
    NoSolutionError
        When no GS yaw gives a verified configuration.
    """
    first = solve_min_drone(instance).configuration.ground_station.yaw
    yaws = [
        first,
        *(float(y) for y in yaw_candidates(instance, yaw_step_deg) if not np.isclose(y, first)),
    ]
    for attempt, yaw in enumerate(yaws):
        plans = maxcap_plans(instance, yaw, target_lambda)
        if plans is None:
            continue
        realized = realize(instance, yaw, plans, target_lambda)
        if realized is None:
            continue
        configuration, _, _ = realized
        statistics = {"gs_yaw_deg": math.degrees(yaw), "gs_yaw_from_min_drone": attempt == 0}
        return SolverOutput(configuration, {"yaw_step_deg": yaw_step_deg}, statistics)
    raise NoSolutionError(
        f"{instance.source}: maxcap: no GS yaw gives chains that reach lambda {target_lambda:g}"
    )
