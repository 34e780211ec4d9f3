"""Link tables of the DCR MILP: nodes, links, yaw combinations, radios and arcs (DESIGN §3).

Everything the model needs is precomputed here with numpy (nodes and links in :mod:`.nodes`,
yaw combinations and radio groups in :mod:`.combos`, arcs in :mod:`.arcs`), so that the Pyomo
model and the matrix model are built from the same data:

- **nodes**: the GS sites (``0`` the GS on a single-GS instance), the ``K`` application UAVs,
  then the candidate sites;
- **links**: unordered node pairs within aligned range (never application-application nor
  GS-GS), each with its length;
- **combos**: per link, every pair of yaws ``(o, p)`` at its two ends with the serving radio at
  both ends and the capacity ``C[i,o,j,p]`` (applications aim at their neighbour, so their end
  is on boresight; a GS with unlimited radios gives every link its own aligned radio);
- **selection**: a candidate GS (multi-GS instances) is used when one of its yaw variables is
  1; one with unlimited radios gets a single yaw variable for that, and its dedicated radios
  time-share against it, so an unused candidate carries nothing;
- **radios**: the time-sharing groups ``(node, yaw, radio)``;
- **arcs**: per session, the directed links it may use.

Edges (:mod:`skyhaul_opt.margins`): a combo that puts a neighbour within the sector margin of a
sector boundary of either end, or whose raw capacity is within the capacity margin of the
threshold, is not offered, so that the MILP cannot return a configuration on an edge (the
serving radio is the shared rule of :func:`~skyhaul_opt.geometry.serving_radio`). Heuristic
seeds keep the margins, so their combos stay.

Reductions, all exact for the model: combos whose capacity cannot carry the smallest demand
that could use the link at the target ``lambda``; links left with no combo; arcs that lie on
no source-sink path of their session; sites with fewer than two links (a relay on a path needs
two); yaws dominated at their node (same radio for every link and no smaller off-boresight
angle on any, when capacity falls with the angle).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from skyhaul_opt.formulations.arcs import session_arcs
from skyhaul_opt.formulations.combos import (
    end_terms,
    link_combos,
    radio_groups,
    unlimited_stations,
    yaw_sets,
)
from skyhaul_opt.formulations.grid import Discretization
from skyhaul_opt.formulations.kinds import GS, SITE
from skyhaul_opt.formulations.nodes import candidate_links, node_arrays, smallest_user_demand
from skyhaul_opt.formulations.yaw_dominance import drop_dominated_yaws
from skyhaul_opt.instance.model import Instance


@dataclass
class Tables:
    """Precomputed data of one DCR MILP.

    Attributes
    ----------
    instance, grid
        What the tables were built from.
    target
        The fixed ``lambda`` (minimum-relay objective), or ``None`` for the budget variant.
    kind, positions
        Node kind (``GS``, ``APP``, ``SITE``) and position, per node.
    site_of
        For site nodes, the index into ``grid.sites``; -1 otherwise.
    yaw_node, yaw_value
        Yaw variables ``z``: the node and the yaw (radians) of each; applications and an
        unlimited GS have none.
    link_ends, link_length
        Links ``(i, j)`` with ``i < j``.
    combo_link, combo_yaw_i, combo_yaw_j, combo_capacity
        Combos: link, yaw variable at each end (-1: none), capacity.
    combo_radio_i, combo_radio_j
        Radio (time-sharing group) of each combo at each end.
    radio_node, radio_yaw
        Per radio group: its node and its yaw variable (-1: always on).
    arc_session, arc_link, arc_tail, arc_head
        Arcs ``x``: session index, link, tail node, head node.
    conflicts
        Pairs of site nodes closer than the safety distance.
    splittable
        Reduced for splittable routing: a link need only carry a share of a session.
    """

    instance: Instance
    grid: Discretization
    target: float | None
    kind: np.ndarray
    positions: np.ndarray
    site_of: np.ndarray
    yaw_node: np.ndarray
    yaw_value: np.ndarray
    link_ends: np.ndarray
    link_length: np.ndarray
    combo_link: np.ndarray
    combo_yaw_i: np.ndarray
    combo_yaw_j: np.ndarray
    combo_capacity: np.ndarray
    combo_radio_i: np.ndarray
    combo_radio_j: np.ndarray
    radio_node: np.ndarray
    radio_yaw: np.ndarray
    arc_session: np.ndarray
    arc_link: np.ndarray
    arc_tail: np.ndarray
    arc_head: np.ndarray
    conflicts: np.ndarray
    reductions: dict[str, int] = field(default_factory=dict)
    splittable: bool = False

    @property
    def sessions(self):
        """The instance's sessions, in order (session index = position)."""
        return self.instance.sessions

    @property
    def gs_nodes(self) -> np.ndarray:
        """Node indices of the GS sites (``instance.sites`` order)."""
        return np.flatnonzero(self.kind == GS)

    @property
    def site_nodes(self) -> np.ndarray:
        """Node indices of the candidate sites."""
        return np.flatnonzero(self.kind == SITE)

    def sizes(self) -> dict[str, int]:
        """Model size: sites, links, yaw pairs, arcs, yaw variables."""
        kept = np.zeros(len(self.kind), dtype=bool)
        kept[self.link_ends.ravel()] = True
        return {
            "sites": int(np.sum((self.kind == SITE) & kept)),
            "links": len(self.link_ends),
            "yaw_pairs": len(self.combo_link),
            "arcs": len(self.arc_session),
            "yaw_variables": len(self.yaw_node),
            "radio_groups": len(self.radio_node),
            "conflicts": len(self.conflicts),
        }


def build_tables(
    instance: Instance,
    grid: Discretization,
    target: float | None = 1.0,
    relay_limit: int | None = None,
    session_nodes: list[np.ndarray | None] | None = None,
    splittable: bool = False,
) -> Tables:
    """Precompute the MILP's data, with every exact reduction applied.

    Parameters
    ----------
    instance
        The instance.
    grid
        Candidate sites and yaw sets.
    target
        Fixed ``lambda`` of the minimum-relay objective; ``None`` for the budget variant
        (``lambda`` is then a variable and only zero-capacity combos are dropped).
    relay_limit
        An upper bound on the relays of the solutions of interest (the budget, the fleet, or
        the relays of a seed). A simple path through ``h`` relays uses ``h`` distinct sites, so
        arcs that lie on no source-sink path of at most ``relay_limit + 1`` hops are dropped.
    session_nodes
        Per session (in ``instance.sessions`` order), a boolean mask over the nodes (GS,
        applications, then the grid's sites) that its arcs may use, or ``None`` for all: a
        large-neighbourhood search fixes the routes of the sessions outside its window so.
        ``None``: no session is restricted.
    splittable
        Tables for splittable routing: a session may send a share of its demand over a link,
        so the reductions that drop links and arcs too weak for a whole demand are off (only
        zero-capacity combos go, as in the budget variant).

    Returns
    -------
    Tables
        The model data.
    """
    kind, _, _ = node_arrays(instance, grid)
    alive = kind == SITE
    while True:
        tables = _build(
            instance, grid, target, relay_limit, alive.copy(), session_nodes, splittable
        )
        used = np.zeros(len(kind), dtype=bool)
        used[tables.arc_tail] = used[tables.arc_head] = True
        unused = alive & ~used
        if not unused.any():
            tables.reductions["sites_kept"] = int(alive.sum())
            return tables
        alive &= used  # sites on no usable arc: drop them and their links, yaws, combos


def _build(instance, grid, target, relay_limit, alive_sites, session_nodes, splittable) -> Tables:
    kind, positions, site_of = node_arrays(instance, grid)
    links, length, conflicts = candidate_links(instance, kind, positions)
    reductions = {"sites_generated": int(np.sum(kind == SITE))}
    sessions = instance.sessions
    demands = np.array([s.demand for s in sessions])
    need = 0.0 if target is None or splittable else target

    for _ in range(len(kind) + 1):
        yaw_node, yaw_value = yaw_sets(instance, grid, kind, site_of)
        keep_yaw = (kind[yaw_node] != SITE) | alive_sites[yaw_node]
        yaw_node, yaw_value = yaw_node[keep_yaw], yaw_value[keep_yaw]
        ok = ~((kind[links[:, 0]] == SITE) & ~alive_sites[links[:, 0]])
        ok &= ~((kind[links[:, 1]] == SITE) & ~alive_sites[links[:, 1]])
        links_now, length_now = links[ok], length[ok]
        ends_i = end_terms(instance, kind, positions, links_now, yaw_node, yaw_value, 0)
        ends_j = end_terms(instance, kind, positions, links_now, yaw_node, yaw_value, 1)
        combo = link_combos(instance, links_now, length_now, ends_i, ends_j)
        c_link, c_yi, c_yj, c_ri, c_rj, c_cap = combo
        # the smallest demand that may use each link: sessions of its app ends, or all
        user_demand = smallest_user_demand(instance, kind, links_now, demands)
        useful = c_cap > 0
        if need > 0:
            useful &= c_cap >= need * user_demand[c_link] * (1 - 1e-12)
        c_link, c_yi, c_yj, c_ri, c_rj, c_cap = (
            v[useful] for v in (c_link, c_yi, c_yj, c_ri, c_rj, c_cap)
        )
        link_alive = np.bincount(c_link, minlength=len(links_now)) > 0
        degree = np.bincount(links_now[link_alive].ravel(), minlength=len(kind))
        dead = alive_sites & (degree < 2)
        if not dead.any():
            break
        alive_sites &= ~dead

    # renumber links to the live ones
    live = np.flatnonzero(link_alive)
    renumber = np.full(len(links_now), -1)
    renumber[live] = np.arange(len(live))
    links_now, length_now = links_now[live], length_now[live]
    c_link = renumber[c_link]

    c_link, c_yi, c_yj, c_ri, c_rj, c_cap, yaw_node, yaw_value = drop_dominated_yaws(
        instance,
        kind,
        positions,
        links_now,
        yaw_node,
        yaw_value,
        (c_link, c_yi, c_yj, c_ri, c_rj, c_cap),
        reductions,
    )

    unlimited = unlimited_stations(instance, kind)
    node_i, key_i = radio_groups(kind, unlimited, links_now, c_link, c_yi, c_ri, 0)
    node_j, key_j = radio_groups(kind, unlimited, links_now, c_link, c_yj, c_rj, 1)
    keys, inverse = np.unique(np.concatenate([key_i, key_j]), return_inverse=True)
    group_i, group_j = inverse[: len(key_i)], inverse[len(key_i) :]
    radio_node = np.zeros(len(keys), dtype=int)
    radio_yaw = np.full(len(keys), -1)
    radio_node[group_i], radio_node[group_j] = node_i, node_j
    radio_yaw[group_i], radio_yaw[group_j] = c_yi, c_yj

    arcs = session_arcs(
        instance, kind, links_now, c_link, c_cap, demands, need, relay_limit, session_nodes
    )
    used_sites = np.zeros(len(kind), dtype=bool)
    used_sites[links_now.ravel()] = True
    conflicts = (
        conflicts[used_sites[conflicts[:, 0]] & used_sites[conflicts[:, 1]]]
        if len(conflicts)
        else conflicts.reshape(0, 2)
    )
    reductions["sites_kept"] = int(np.sum((kind == SITE) & used_sites))
    return Tables(
        instance=instance,
        grid=grid,
        target=target,
        kind=kind,
        positions=positions,
        site_of=site_of,
        yaw_node=yaw_node,
        yaw_value=yaw_value,
        link_ends=links_now,
        link_length=length_now,
        combo_link=c_link,
        combo_yaw_i=c_yi,
        combo_yaw_j=c_yj,
        combo_capacity=c_cap,
        combo_radio_i=group_i,
        combo_radio_j=group_j,
        radio_node=radio_node,
        radio_yaw=radio_yaw,
        arc_session=arcs[0],
        arc_link=arcs[1],
        arc_tail=arcs[2],
        arc_head=arcs[3],
        conflicts=conflicts,
        reductions=reductions,
        splittable=splittable,
    )
