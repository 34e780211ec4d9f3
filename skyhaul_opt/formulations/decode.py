"""Decode a MILP solution into a configuration, and encode a configuration as a warm start.

Decoding follows each session's arcs from its source to its sink (ignoring any circulation
the solver may leave elsewhere), keeps as relays only the sites that a route uses, gives
them the chosen yaws, and aims every application at its neighbour. Split flows are
decomposed into paths. On a multi-GS instance a session's GS end is whichever GS its arcs
reach (a virtual terminal joins the GS nodes), and the configuration lists the fixed GSs and
the candidates that some route uses.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from skyhaul_opt.configuration.model import Configuration, NodePose, PathShare
from skyhaul_opt.errors import SkyhaulError
from skyhaul_opt.formulations.kinds import ANY_GS, APP, GS, SITE
from skyhaul_opt.formulations.nodes import terminal_nodes
from skyhaul_opt.formulations.tables import Tables
from skyhaul_opt.formulations.variant import Variant, terminals
from skyhaul_opt.geometry import serving_radio
from skyhaul_opt.instance.naming import relay_namer
from skyhaul_opt.mip.model import MatrixModel

ON = 0.5  # binary threshold
FLOW_EPS = 1e-7


class FormulationError(SkyhaulError):
    """The model and the verifier disagree: a bug in the formulation or its decoding."""

    exit_code = 4


def _follow(tables: Tables, x: np.ndarray, session: int, source: int, sink: int) -> list[int]:
    chosen = np.flatnonzero((tables.arc_session == session) & (x > ON))
    nxt = {int(tables.arc_tail[a]): int(tables.arc_head[a]) for a in chosen}
    for tail, head in list(nxt.items()):  # the virtual terminal ANY_GS joins the GS nodes
        if source == ANY_GS and tables.kind[tail] == GS:
            nxt[ANY_GS] = tail
        if sink == ANY_GS and tables.kind[head] == GS:
            nxt[head] = ANY_GS
    path = [source]
    while path[-1] != sink:
        if path[-1] not in nxt or len(path) > len(tables.kind):
            raise FormulationError(
                f"MILP decoding: session {tables.sessions[session].id} has no path to its sink"
            )
        path.append(nxt[path[-1]])
    return [n for n in path if n != ANY_GS]


def _decompose(tables: Tables, x: np.ndarray, session: int, source: int, sink: int):
    """Path decomposition of a split flow: ``[(path, fraction), ...]``."""
    arcs = np.flatnonzero((tables.arc_session == session) & (x > FLOW_EPS))
    flow = {(int(tables.arc_tail[a]), int(tables.arc_head[a])): float(x[a]) for a in arcs}
    for (tail, head), value in list(flow.items()):  # the virtual terminal joins the GS nodes
        if source == ANY_GS and tables.kind[tail] == GS:
            flow[(ANY_GS, tail)] = flow.get((ANY_GS, tail), 0.0) + value
        if sink == ANY_GS and tables.kind[head] == GS:
            flow[(head, ANY_GS)] = flow.get((head, ANY_GS), 0.0) + value
    total = sum(v for (t, _), v in flow.items() if t == source)
    paths = []
    while True:
        # depth-first search for a source-sink path over arcs with flow left
        stack, seen, parent = [source], {source}, {}
        while stack and sink not in parent:
            node = stack.pop()
            for (t, h), value in flow.items():
                if t == node and value > FLOW_EPS and h not in seen:
                    parent[h] = node
                    seen.add(h)
                    stack.append(h)
        if sink not in parent:
            break
        path = [sink]
        while path[-1] != source:
            path.append(parent[path[-1]])
        path.reverse()
        amount = min(flow[(a, b)] for a, b in itertools.pairwise(path))
        for a, b in itertools.pairwise(path):
            flow[(a, b)] -= amount
        paths.append((path, amount / total))
    if not paths:
        raise FormulationError(
            f"MILP decoding: session {tables.sessions[session].id} carries no flow"
        )
    scale = sum(f for _, f in paths)
    return [([n for n in p if n != ANY_GS], f / scale) for p, f in paths]


def decode(
    tables: Tables, model: MatrixModel, variant: Variant, values: np.ndarray
) -> tuple[Configuration, float | None]:
    """The configuration of a MILP solution, and the model's ``lambda`` (budget variant).

    Raises
    ------
    FormulationError
        When a session has no path in the solution.
    """
    cols = model.columns
    z = values[cols.z : cols.z + len(tables.yaw_node)]
    x = values[cols.x : cols.x + len(tables.arc_session)]
    chosen_yaw = {}
    for variable in np.flatnonzero(z > ON):
        chosen_yaw[int(tables.yaw_node[variable])] = float(tables.yaw_value[variable])
    sources, sinks = terminals(tables)
    node_paths: dict[int, list[tuple[list[int], float]]] = {}
    for s in range(len(tables.sessions)):
        if variant.splittable:
            node_paths[s] = _decompose(tables, x, s, sources[s], sinks[s])
        else:
            node_paths[s] = [(_follow(tables, x, s, sources[s], sinks[s]), 1.0)]

    used_sites = sorted(
        {
            n
            for shares in node_paths.values()
            for p, _ in shares
            for n in p
            if tables.kind[n] == SITE
        }
    )
    instance = tables.instance
    node_of = terminal_nodes(instance)
    names = {node: node_id for node_id, node in node_of.items()}
    relays = []
    name = relay_namer(tables.instance)
    for number, node in enumerate(used_sites, start=1):
        names[node] = name(number)
        x_, y_ = tables.positions[node]
        relays.append(NodePose(names[node], float(x_), float(y_), chosen_yaw.get(node, 0.0)))
    routes = {
        tables.sessions[s].id: tuple(PathShare(tuple(names[n] for n in p), f) for p, f in shares)
        for s, shares in node_paths.items()
    }
    neighbour: dict[int, int] = {}
    for shares in node_paths.values():
        for path, _ in shares:
            first, last = path[0], path[-1]
            if tables.kind[first] == APP:
                neighbour.setdefault(first, path[1])
            if tables.kind[last] == APP:
                neighbour.setdefault(last, path[-2])
    apps = []
    for app in instance.applications:
        target = tables.positions[neighbour[node_of[app.id]]]
        yaw = math.atan2(target[1] - app.y, target[0] - app.x)
        apps.append(NodePose(app.id, app.x, app.y, yaw))
    on_routes = {n for shares in node_paths.values() for p, _ in shares for n in p}
    stations = [
        NodePose(site.id, site.x, site.y, chosen_yaw.get(int(g), 0.0))
        for g, site in zip(tables.gs_nodes, instance.sites, strict=True)
        if site.fixed or int(g) in on_routes
    ]
    lam = float(values[cols.lam]) if cols.lam is not None else None
    configuration = Configuration(
        stations[0], tuple(relays), tuple(apps), routes, tuple(stations[1:])
    )
    return configuration, lam


def warm_start(
    tables: Tables,
    model: MatrixModel,
    variant: Variant,
    configuration: Configuration,
    lam: float,
) -> np.ndarray | None:
    """A feasible column vector for a (verifier-feasible) seed configuration.

    The seed's relays must be sites of the grid (the grid adds seed positions exactly); a
    seed yaw that the tables dropped as dominated is replaced by its dominating yaw. Returns
    ``None`` when the seed cannot be expressed on these tables (e.g. an arc was pruned).
    """
    cols = model.columns
    values = np.zeros(cols.count)
    instance = tables.instance
    node_of = terminal_nodes(instance)
    site_nodes = tables.site_nodes
    for relay in configuration.relays:
        gaps = np.hypot(*(tables.positions[site_nodes] - [relay.x, relay.y]).T)
        if len(gaps) == 0 or gaps.min() > 1e-6:
            return None
        node_of[relay.id] = int(site_nodes[np.argmin(gaps)])

    # yaw variables
    yaw_var = {}
    poses = {node_of[p.id]: p for p in (*configuration.ground_stations, *configuration.relays)}
    for node, pose in poses.items():
        variables = np.flatnonzero(tables.yaw_node == node)
        if len(variables) == 0:
            continue
        is_gs = tables.kind[node] == GS
        layout = instance.sites[node].radios if is_gs else instance.relay_radios
        chosen: int | None = int(variables[0])  # unlimited radios: a candidate's use
        if not layout.unlimited:
            chosen = _matching_yaw(tables, node, variables, pose.yaw, layout)
        if chosen is None:
            return None
        yaw_var[node] = chosen
        values[cols.z + chosen] = 1.0

    # arcs
    lookup = {
        (int(s), int(t), int(h)): a
        for a, (s, t, h) in enumerate(
            zip(tables.arc_session, tables.arc_tail, tables.arc_head, strict=True)
        )
    }
    link_load = np.zeros(len(tables.link_ends))
    for s, session in enumerate(tables.sessions):
        for share in configuration.routes[session.id]:
            nodes = [node_of[n] for n in share.path]
            for t, h in itertools.pairwise(nodes):
                arc = lookup.get((s, t, h))
                if arc is None:
                    return None
                values[cols.x + arc] += share.fraction * (
                    lam if variant.target is None and variant.splittable else 1.0
                )
                if cols.w is not None:
                    values[cols.w + arc] = lam
                link_load[tables.arc_link[arc]] += session.demand * share.fraction
    if cols.lam is not None:
        values[cols.lam] = lam

    # time shares: each used link on the combo of the chosen yaws, at lambda * load / C
    scale = lam if variant.target is None else variant.target
    for link in np.flatnonzero(link_load > 0):
        i, j = tables.link_ends[link]
        yi, yj = yaw_var.get(int(i), -1), yaw_var.get(int(j), -1)
        combo = np.flatnonzero(
            (tables.combo_link == link) & (tables.combo_yaw_i == yi) & (tables.combo_yaw_j == yj)
        )
        if len(combo) == 0:
            return None
        values[cols.g + combo[0]] = min(
            1.0, scale * link_load[link] / tables.combo_capacity[combo[0]]
        )
    if cols.v is not None:
        for k, link in enumerate(cols.aim_link):
            if any(values[cols.x + a] > 0 for a in np.flatnonzero(tables.arc_link == link)):
                values[cols.v + k] = 1.0
    return values


def _matching_yaw(tables, node, variables, yaw, layout) -> int | None:
    """The yaw variable at ``node`` equal to ``yaw``, or one that dominates it.

    Dominating means the same radios and no larger off-boresight angles on the node's links:
    the tables may have dropped the seed's own yaw as dominated
    (:func:`~.yaw_dominance.dominated_yaws`).
    """
    period = layout.period
    values = tables.yaw_value[variables]
    gap = np.abs((values - yaw + period / 2) % period - period / 2)
    if gap.min() < 1e-9:
        return int(variables[np.argmin(gap)])
    ends = tables.link_ends
    incident = np.flatnonzero((ends[:, 0] == node) | (ends[:, 1] == node))
    other = np.where(ends[incident, 0] == node, ends[incident, 1], ends[incident, 0])
    delta = tables.positions[other] - tables.positions[node]
    bearings = np.arctan2(delta[:, 1], delta[:, 0])
    candidates = np.concatenate([[yaw], values])
    radio, alpha = serving_radio(bearings[None, :], candidates[:, None], layout.offsets_array)
    same = (radio[1:] == radio[0]).all(axis=1)
    no_worse = (np.abs(alpha[1:]) <= np.abs(alpha[0]) + 1e-12).all(axis=1)
    good = np.flatnonzero(same & no_worse)
    return int(variables[good[0]]) if len(good) else None
