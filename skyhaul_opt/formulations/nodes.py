"""Nodes and candidate links of the DCR MILP tables (DESIGN §3).

Nodes, in order: the GS sites (node 0 is the GS on a single-GS instance), the application
UAVs, then the grid's candidate relay sites. Links are unordered node pairs within the aligned
range at the threshold, never application-application nor GS-GS (a GS is a terminal, never a
transit node); relay sites closer than the safety distance are conflicts instead.
"""

from __future__ import annotations

import numpy as np

from skyhaul_opt.formulations.grid import Discretization, site_positions
from skyhaul_opt.formulations.kinds import APP, GS, SITE
from skyhaul_opt.instance.model import Instance


def terminal_nodes(instance: Instance) -> dict[str, int]:
    """The node index of every GS site and application, by id (the sites come first)."""
    ids = [s.id for s in instance.sites] + [a.id for a in instance.applications]
    return {node_id: index for index, node_id in enumerate(ids)}


def node_arrays(instance: Instance, grid: Discretization):
    """Per node: its kind, position and index into the grid's sites (-1 for GS and apps)."""
    apps = instance.app_positions
    stations = site_positions(instance)
    positions = np.vstack([stations, apps, grid.sites])
    count = len(stations)
    kind = np.concatenate(
        [np.full(count, GS), np.full(len(apps), APP), np.full(len(grid.sites), SITE)]
    ).astype(int)
    site_of = np.concatenate(
        [np.full(count, -1), np.full(len(apps), -1), np.arange(len(grid.sites))]
    )
    return kind, positions, site_of


def candidate_links(instance, kind, positions):
    """Links ``(i, j)``, ``i < j``, within the aligned range, their lengths, and conflicts."""
    reach = float(instance.profile.max_range(instance.profile.threshold))
    safety = instance.flight.safety_distance
    n = len(kind)
    i, j = np.triu_indices(n, k=1)
    delta = positions[j] - positions[i]
    length = np.hypot(delta[:, 0], delta[:, 1])
    both_apps = (kind[i] == APP) & (kind[j] == APP)
    both_apps |= (kind[i] == GS) & (kind[j] == GS)  # no GS-GS link either: a GS is no transit
    too_close = (kind[i] == SITE) & (kind[j] == SITE) & (length < safety)
    keep = (length <= reach) & (length > 0) & ~both_apps & ~too_close
    conflicts = np.column_stack([i[too_close], j[too_close]])
    return np.column_stack([i[keep], j[keep]]), length[keep], conflicts


def smallest_user_demand(instance, kind, links, demands):
    """Per link, the smallest demand of a session that could route over it."""
    app_demand = np.full(len(kind), np.inf)
    node_of = terminal_nodes(instance)
    for session in instance.sessions:
        node = node_of[session.app]
        app_demand[node] = min(app_demand[node], session.demand)
    smallest = demands.min() if len(demands) else 0.0
    i, j = links[:, 0], links[:, 1]
    return np.where(
        kind[i] == APP, app_demand[i], np.where(kind[j] == APP, app_demand[j], smallest)
    )
