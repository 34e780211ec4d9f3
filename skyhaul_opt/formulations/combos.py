"""Yaw variables and yaw combinations of the DCR MILP's links (DESIGN §3).

Every GS with finite radios or a choice (a candidate) and every relay site gets yaw
variables; per link, every pair of yaws at its two ends is a combo with the serving radio at
both ends and its capacity, 0 on an edge (:mod:`skyhaul_opt.margins`). Radios that time-share
are grouped by ``(yaw variable, radio)``; an application is one group, and a GS with
unlimited radios gives each of its links a dedicated group (bounded by the candidate's
selection variable, if it has one).
"""

from __future__ import annotations

import numpy as np

from skyhaul_opt.formulations.grid import Discretization
from skyhaul_opt.formulations.kinds import APP, GS, SITE
from skyhaul_opt.geometry import sector_clearance, serving_radio
from skyhaul_opt.instance.model import Instance, RadioLayout
from skyhaul_opt.margins import capacity_clear, sector_clear


def node_layouts(instance: Instance, kind: np.ndarray) -> list[tuple[np.ndarray, RadioLayout]]:
    """The radio layout of each yawed node: a node mask per GS site, then the relay sites."""
    found = []
    for g, site in enumerate(instance.sites):  # GS nodes are 0..G-1, in the sites' order
        mask = np.zeros(len(kind), dtype=bool)
        mask[g] = True
        found.append((mask, site.radios))
    return [*found, (kind == SITE, instance.relay_radios)]


def yaw_sets(instance: Instance, grid: Discretization, kind: np.ndarray, site_of: np.ndarray):
    """Yaw variables: (node, yaw) for every GS with finite radios or a choice, and every site.

    A fixed GS with unlimited radios has none (nothing to choose); a candidate one has the
    single yaw 0, its selection.
    """
    nodes, values = [], []
    for node, node_kind in enumerate(kind):
        if node_kind == GS:
            site = instance.sites[node]
            if not site.radios.unlimited:
                yaws = grid.yaws_of_gs(node)
            elif not site.fixed:
                yaws = np.zeros(1)
            else:
                continue
        elif node_kind == SITE:
            yaws = grid.site_yaws[site_of[node]]
        else:
            continue
        nodes += [node] * len(yaws)
        values += list(yaws)
    return np.array(nodes, dtype=int), np.array(values, dtype=float)


def end_terms(instance, kind, positions, links, yaw_node, yaw_value, end):
    """Per (link, yaw at this end): yaw variable, radio, off-boresight angle, sector margin kept."""
    this, other = links[:, end], links[:, 1 - end]
    bearing = np.arctan2(
        positions[other, 1] - positions[this, 1], positions[other, 0] - positions[this, 0]
    )
    order = np.argsort(yaw_node, kind="stable")
    sorted_nodes = yaw_node[order]
    start = np.searchsorted(sorted_nodes, this, side="left")
    stop = np.searchsorted(sorted_nodes, this, side="right")
    count = np.maximum(stop - start, 1)  # nodes without yaw variables: one fixed pseudo-yaw
    link_index = np.repeat(np.arange(len(links)), count)
    within = np.arange(len(link_index)) - np.repeat(np.cumsum(count) - count, count)
    has_yaw = np.repeat(stop > start, count)
    yaw_var = np.full(len(link_index), -1)
    if len(order):
        slot = np.minimum(np.repeat(start, count) + within, len(order) - 1)
        yaw_var = np.where(has_yaw, order[slot], -1)
    radio = np.full(len(link_index), -1)
    alpha = np.zeros(len(link_index))
    clear = np.ones(len(link_index), dtype=bool)
    for nodes, layout in node_layouts(instance, kind):
        if layout.unlimited:
            continue
        mask = has_yaw & nodes[this[link_index]]
        args = (bearing[link_index[mask]], yaw_value[yaw_var[mask]], layout.offsets_array)
        r, a = serving_radio(*args)
        radio[mask], alpha[mask] = r, a
        clear[mask] = sector_clear(sector_clearance(*args))
    return link_index, yaw_var, radio, alpha, clear


def link_combos(instance, links, length, ends_i, ends_j):
    """Every yaw pair of every link; capacity 0 where the combo is on an edge."""
    li, yi, ri, ai, ci = ends_i
    lj, yj, rj, aj, cj = ends_j
    count_i = np.bincount(li, minlength=len(links))
    count_j = np.bincount(lj, minlength=len(links))
    start_i = np.cumsum(count_i) - count_i
    start_j = np.cumsum(count_j) - count_j
    pairs = count_i * count_j
    link = np.repeat(np.arange(len(links)), pairs)
    offset = np.arange(len(link)) - np.repeat(np.cumsum(pairs) - pairs, pairs)
    a = start_i[link] + offset // count_j[link]
    b = start_j[link] + offset % count_j[link]
    profile = instance.profile
    raw = profile.raw(length[link], np.degrees(ai[a]), np.degrees(aj[b]))
    clear = ci[a] & cj[b] & capacity_clear(profile, raw)
    capacity = np.where(clear, profile.clip(raw), 0.0)
    return link, yi[a], yj[b], ri[a], rj[b], capacity


def radio_groups(kind, unlimited, links, combo_link, combo_yaw, combo_radio, end):
    """Radio-group ids for one end of every combo, and per group its node and yaw variable."""
    node = links[combo_link, end]
    # group key: a sited/GS radio is (yaw var, radio); an app is its node; a dedicated GS
    # radio is its link.
    dedicated = (kind[node] == GS) & unlimited[node]
    app = kind[node] == APP
    key = np.where(
        app, -1 - node, np.where(dedicated, -(10**9) - combo_link, combo_yaw * 4096 + combo_radio)
    )
    return node, key


def unlimited_stations(instance: Instance, kind: np.ndarray) -> np.ndarray:
    """Per node: whether it is a GS with unlimited radios."""
    found = np.zeros(len(kind), dtype=bool)
    found[np.flatnonzero(kind == GS)] = [s.radios.unlimited for s in instance.sites]
    return found
