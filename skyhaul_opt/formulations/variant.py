"""Which DCR program, and where its variables sit in the column vector.

Shared by the matrix model, the Pyomo model (which exposes its values in the same column
order), decoding and warm starts.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from skyhaul_opt.formulations.kinds import ANY_GS, GS
from skyhaul_opt.formulations.nodes import terminal_nodes
from skyhaul_opt.formulations.tables import Tables


def lambda_floor(tables: Tables) -> float:
    """A lower bound on ``lambda`` that every valid configuration exceeds (budget variant).

    With ``lambda = 0`` every capacity row holds and a route could use links that do not
    exist, which the verifier rightly rejects, so ``lambda`` must be kept positive. Every link
    of a valid configuration has capacity >= the threshold, and a radio carries each session at
    most twice (in and out), so its utilization is <= ``2 sum_k T_k / threshold`` and
    ``lambda >= threshold / (2 sum_k T_k)``. A GS with an uplink ``U`` carries at most the
    total demand, so it allows ``lambda >= U / sum_k T_k``. Half of the smaller is a safe
    floor well above solver tolerances.
    """
    total = sum(s.demand for s in tables.sessions)
    uplinks = [s.uplink for s in tables.instance.sites if s.uplink is not None]
    least = min([tables.instance.profile.threshold / 2, *uplinks])
    return 0.5 * least / total


@dataclass(frozen=True)
class Variant:
    """Which DCR program: fixed ``lambda`` (minimum relays) or a relay budget (max ``lambda``).

    Parameters
    ----------
    target
        Fixed ``lambda`` for the minimum-relay objective; ``None`` for the budget variant.
    budget
        Relay budget of the budget variant.
    splittable
        Routing as splittable flows (continuous ``x``).
    gs_cost
        Multi-GS instances: what using a candidate GS costs, in relays. It is added to the
        minimum-relay objective, and counts against the budget of the budget variant.
    """

    target: float | None = 1.0
    budget: int | None = None
    splittable: bool = False
    gs_cost: float = 0.0

    def __post_init__(self) -> None:
        if (self.target is None) == (self.budget is None):
            raise ValueError("give exactly one of a target lambda and a relay budget")


@dataclass
class ColumnLayout:
    """Where each variable family starts in the column vector."""

    z: int
    x: int
    g: int
    lam: int | None
    w: int | None
    v: int | None
    count: int
    aim_app: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    aim_link: np.ndarray = field(default_factory=lambda: np.zeros(0, int))


def _aim_columns(tables: Tables, variant: Variant) -> tuple[np.ndarray, np.ndarray]:
    """(app node, link) pairs of the applications whose routes could use two first hops.

    An application has one radio, aimed at one neighbour. A non-splittable session has one
    first hop, so only an application with two sessions needs the choice; with splittable
    routing every application does (its flow may not fan out over two first hops).
    """
    apps, links = [], []
    ends = tables.link_ends
    node_of = terminal_nodes(tables.instance)
    for app in tables.instance.applications:
        index = node_of[app.id]
        if len(app.directions) < 2 and not variant.splittable:
            continue
        incident = np.flatnonzero((ends[:, 0] == index) | (ends[:, 1] == index))
        apps += [index] * len(incident)
        links += list(incident)
    return np.array(apps, dtype=int), np.array(links, dtype=int)


def layout_columns(tables: Tables, variant: Variant) -> ColumnLayout:
    """The column layout for a variant."""
    n_z, n_x, n_g = len(tables.yaw_node), len(tables.arc_session), len(tables.combo_link)
    z, x, g = 0, n_z, n_z + n_x
    cursor = g + n_g
    lam = w = None
    if variant.target is None:
        lam = cursor
        cursor += 1
        if not variant.splittable:
            w = cursor
            cursor += n_x
    aim_app, aim_link = _aim_columns(tables, variant)
    v = cursor if len(aim_app) else None
    cursor += len(aim_app)
    return ColumnLayout(z, x, g, lam, w, v, cursor, aim_app, aim_link)


def fleet_limit(tables: Tables, variant: Variant, relay_limit: int | None) -> int | None:
    """The most relays allowed: the fleet, the budget and any known bound, whichever is least."""
    given = [tables.instance.max_relays, variant.budget, relay_limit]
    limits = [v for v in given if v is not None]
    return min(limits) if limits else None


def terminals(tables: Tables) -> tuple[np.ndarray, np.ndarray]:
    """Source and sink node of every session.

    The GS end is node 0 with one GS, and ``ANY_GS`` with several (see :func:`at_terminal`).
    """
    stations = tables.gs_nodes
    gs_end = int(stations[0]) if len(stations) == 1 else ANY_GS
    app_node = terminal_nodes(tables.instance)
    sources, sinks = [], []
    for session in tables.sessions:
        app = app_node[session.app]
        upstream = session.direction == "upstream"
        sources.append(app if upstream else gs_end)
        sinks.append(gs_end if upstream else app)
    return np.array(sources, dtype=int), np.array(sinks, dtype=int)


def at_terminal(tables: Tables, nodes: np.ndarray, terminal: np.ndarray) -> np.ndarray:
    """Whether each node is its terminal (``ANY_GS``: whether it is a GS node)."""
    return (nodes == terminal) | ((terminal == ANY_GS) & (tables.kind[nodes] == GS))
