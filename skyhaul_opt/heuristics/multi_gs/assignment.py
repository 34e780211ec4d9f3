"""Each application to one GS: fewest chain relays, within the GSs' radio and uplink capacity.

The cost of serving application ``a`` from site ``g`` is the chain bound of that pair at the
target, ``ceil(d(a, g) / max_range(target * load_a)) - 1`` relays (:mod:`skyhaul_opt.bounds`),
plus a tie-break of a millionth per metre (the nearer GS among equals). Each used site takes at
most ``target * load`` of:

- its uplink (``uplink_mbps``), when finite;
- ``M * C*`` for a GS with ``M`` radios, ``C*`` the best capacity of any link at least the
  safety distance long (the GS part of :func:`skyhaul_opt.bounds.gs_capacity_bound`).

An application's sessions stay together: its one radio points one way. The assignment is a
small binary program (one variable per application and site) solved by HiGHS through
``scipy.optimize.milp``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp

from skyhaul_opt.bounds import best_link_capacity, chain_relays
from skyhaul_opt.instance.model import GroundStationSite, Instance

TIE_BREAK_PER_M = 1e-6
ASSIGNMENT_TIME_LIMIT_S = 60.0


def chain_cost(instance: Instance, app_id: str, site: GroundStationSite, target: float) -> float:
    """Relays a chain from the application to the site needs at least (``inf``: out of reach)."""
    app = instance.application_index[app_id]
    load = max(target, 1e-9) * instance.app_load(app_id)
    distance = math.hypot(app.x - site.x, app.y - site.y)
    relays = chain_relays(instance.profile, distance, load)
    return math.inf if relays is None else float(relays)


def assign_applications(
    instance: Instance, sites: Sequence[GroundStationSite], target: float
) -> dict[str, str] | None:
    """The cheapest assignment of applications to ``sites``, or ``None`` when none fits.

    Parameters
    ----------
    instance
        The instance.
    sites
        The sites in use.
    target
        The satisfaction the loads are scaled by.

    Returns
    -------
    dict or None
        Application id -> site id; ``None`` when the capacities admit no assignment.
    """
    apps = [a.id for a in instance.applications]
    n, m = len(apps), len(sites)
    cost = np.array(
        [[chain_cost(instance, a, s, target) for s in sites] for a in apps], dtype=float
    )
    reachable = np.isfinite(cost)
    if not reachable.any(axis=1).all():
        return None
    distance = np.array(
        [[math.hypot(app.x - s.x, app.y - s.y) for s in sites] for app in instance.applications]
    )
    objective = np.where(reachable, cost, 0.0) + TIE_BREAK_PER_M * distance
    upper = reachable.astype(float).ravel()  # unreachable pairs are fixed at 0
    one_site = np.zeros((n, n * m))
    for i in range(n):
        one_site[i, i * m : (i + 1) * m] = 1.0
    constraints = [LinearConstraint(one_site, 1.0, 1.0)]
    loads = np.array([target * instance.app_load(a) for a in apps])
    best = best_link_capacity(instance.profile, instance.flight.safety_distance)
    for j, site in enumerate(sites):
        capacity = [] if site.radios.count is None else [site.radios.count * best]
        if site.uplink is not None:
            capacity.append(site.uplink)
        if capacity and loads.sum() > min(capacity):
            row = np.zeros(n * m)
            row[j::m] = loads
            constraints.append(LinearConstraint(row[None, :], -np.inf, min(capacity)))
    found = milp(
        objective.ravel(),
        constraints=constraints,
        integrality=np.ones(n * m),
        bounds=Bounds(np.zeros(n * m), upper),
        # proven optimal, so that the tie-break to the nearer GS holds; a few hundred
        # binaries, which HiGHS settles in milliseconds (time_limit only bounds a pathology)
        options={"mip_rel_gap": 0.0, "time_limit": ASSIGNMENT_TIME_LIMIT_S},
    )
    if not found.success or found.x is None:
        return None
    chosen = np.asarray(found.x).reshape(n, m).argmax(axis=1)
    return {a: sites[j].id for a, j in zip(apps, chosen, strict=True)}
