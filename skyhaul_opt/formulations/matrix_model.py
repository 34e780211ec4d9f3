"""The DCR MILP as sparse matrices (the fast build path), the same model as :mod:`.dcr_pyomo`.

Columns, in order: ``z`` (yaw variables), ``x`` (arcs), ``g`` (time shares of yaw
combinations), then, in the budget variant, ``lambda`` and (non-splittable) ``w = lambda x``,
then ``v`` (the aim of applications that have two sessions). Rows are the constraints of
DESIGN §3, one helper per family (listed in :mod:`.dcr_pyomo`'s docstring); each row block is
assembled with numpy in one go, so building costs milliseconds where a Pyomo build costs
seconds. The generic parts (the model, its row blocks, HiGHS) are in :mod:`skyhaul_opt.mip`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skyhaul_opt.formulations.kinds import GS, SITE
from skyhaul_opt.formulations.tables import Tables
from skyhaul_opt.formulations.variant import (
    ColumnLayout,
    Variant,
    at_terminal,
    fleet_limit,
    lambda_floor,
    layout_columns,
    terminals,
)
from skyhaul_opt.mip.model import MatrixModel, RowBlocks


@dataclass(frozen=True)
class _Build:
    """What every constraint family needs: the tables, the variant and the column indices."""

    tables: Tables
    variant: Variant
    cols: ColumnLayout
    z_index: np.ndarray
    x_index: np.ndarray
    g_index: np.ndarray
    site_z: np.ndarray  # which yaw variables belong to relay sites
    deployed_cols: dict[int, list[int]]  # per site node, the z columns of u[p]
    candidate_z: np.ndarray  # which yaw variables belong to candidate GS sites (their use)

    @property
    def budget(self) -> bool:
        return self.variant.target is None


def build_matrix_model(
    tables: Tables,
    variant: Variant,
    relay_limit: int | None = None,
    relay_floor: int | None = None,
) -> MatrixModel:
    """Assemble the MILP of DESIGN §3 from the tables.

    Parameters
    ----------
    tables
        Precomputed model data.
    variant
        Fixed-``lambda`` or budget, splittable or not.
    relay_limit
        Allow at most this many relays (e.g. the relays of a seed).
    relay_floor
        A proven lower bound on the relays (minimum-relay variant only): the row
        ``sum relays >= relay_floor`` lets the solver prove optimality as soon as it meets it.

    Returns
    -------
    MatrixModel
        Costs, bounds, integrality, the sparse constraint matrix and row bounds.
    """
    if variant.target is not None and tables.target != variant.target:
        raise ValueError("the tables were reduced for another target lambda")
    if variant.splittable and not tables.splittable:
        raise ValueError("the tables were reduced for whole demands; splittable routing needs more")
    cols = layout_columns(tables, variant)
    n_z, n_x, n_g = len(tables.yaw_node), len(tables.arc_session), len(tables.combo_link)
    z_index = np.arange(n_z) + cols.z
    build = _Build(
        tables=tables,
        variant=variant,
        cols=cols,
        z_index=z_index,
        x_index=np.arange(n_x) + cols.x,
        g_index=np.arange(n_g) + cols.g,
        site_z=tables.kind[tables.yaw_node] == SITE,
        deployed_cols=_deployed_columns(tables, z_index),
        candidate_z=_candidate_gs(tables)[tables.yaw_node],
    )
    cost, lower, upper, integer = _objective(build)
    rows = RowBlocks()
    _yaw_choice(build, rows)
    _flow(build, rows)
    _ground_station_use(build, rows)
    _capacity(build, rows)
    _uplinks(build, rows)
    _linearized_load(build, rows)
    _radio_time_sharing(build, rows)
    _aim(build, rows)
    _separation(build, rows)
    _relay_count(build, rows, relay_limit, relay_floor)
    return rows.model(cost, lower, upper, integer, "max" if build.budget else "min", cols)


def _objective(b: _Build) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Objective (4: min relays, or max lambda), column bounds and integrality."""
    cols, tables = b.cols, b.tables
    n_z, n_x = len(b.z_index), len(b.x_index)
    cost = np.zeros(cols.count)
    lower = np.zeros(cols.count)
    upper = np.ones(cols.count)
    integer = np.zeros(cols.count, dtype=bool)
    integer[cols.z : cols.z + n_z] = True
    integer[cols.x : cols.x + n_x] = not b.variant.splittable
    if cols.v is not None:
        integer[cols.v :] = True
    if b.budget:
        cost[cols.lam] = -1.0  # maximize lambda
        lower[cols.lam] = lambda_floor(tables)
    else:
        cost[cols.z : cols.z + n_z] = b.site_z.astype(float)  # minimize relays
        cost[cols.z : cols.z + n_z] += b.variant.gs_cost * b.candidate_z  # and GSs used
    return cost, lower, upper, integer


def _yaw_choice(b: _Build, rows: RowBlocks) -> None:
    """The ``z`` variables: one yaw per fixed GS, at most one per candidate GS and per site."""
    kind, tables = b.tables.kind, b.tables
    gs_z = np.flatnonzero(kind[tables.yaw_node] == GS)
    if len(gs_z):
        stations, gs_row = np.unique(tables.yaw_node[gs_z], return_inverse=True)
        fixed = np.array([tables.instance.sites[g].fixed for g in stations])
        rows.block(
            "gs_yaw",
            len(stations),
            gs_row,
            b.z_index[gs_z],
            np.ones(len(gs_z)),
            np.where(fixed, 1.0, -np.inf),
            1,
        )
    sites_with_z, site_row = np.unique(tables.yaw_node[b.site_z], return_inverse=True)
    rows.block(
        "one_yaw",
        len(sites_with_z),
        site_row,
        b.z_index[b.site_z],
        np.ones(int(b.site_z.sum())),
        -np.inf,
        1,
    )


def _flow(b: _Build, rows: RowBlocks) -> None:
    """1. Flow: leave the source, reach the sink, conserve at sites, use only deployed sites."""
    tables, variant, cols, x_index = b.tables, b.variant, b.cols, b.x_index
    kind = tables.kind
    sources, sinks = terminals(tables)
    arc_s = tables.arc_session
    out_of_source = at_terminal(tables, tables.arc_tail, sources[arc_s])
    into_sink = at_terminal(tables, tables.arc_head, sinks[arc_s])
    sessions = len(tables.sessions)
    flow_rhs = 0.0 if (b.budget and variant.splittable) else 1.0
    for name, mask in (("leave_source", out_of_source), ("reach_sink", into_sink)):
        r = list(arc_s[mask])
        c = list(x_index[mask])
        v = [1.0] * len(r)
        if b.budget and variant.splittable:  # flows carry lambda of the demand
            r += list(range(sessions))
            c += [cols.lam] * sessions
            v += [-1.0] * sessions
        rows.block(name, sessions, r, c, v, flow_rhs, flow_rhs)
    # no arc into the source or out of the sink (arcs are built that way), so conservation:
    head_site = kind[tables.arc_head] == SITE
    tail_site = kind[tables.arc_tail] == SITE
    keys = np.concatenate(
        [
            arc_s[head_site] * len(kind) + tables.arc_head[head_site],
            arc_s[tail_site] * len(kind) + tables.arc_tail[tail_site],
        ]
    )
    unique_keys, key_row = np.unique(keys, return_inverse=True)
    n_in = int(head_site.sum())
    rows.block(
        "conserve",
        len(unique_keys),
        key_row,
        np.concatenate([x_index[head_site], x_index[tail_site]]),
        np.concatenate([np.ones(n_in), -np.ones(int(tail_site.sum()))]),
        0,
        0,
    )
    # deployed: flow into a site is at most its deployment u[p] = sum_o z[p, o]
    in_keys, in_row = np.unique(
        arc_s[head_site] * len(kind) + tables.arc_head[head_site], return_inverse=True
    )
    site_of_row = in_keys % len(kind)
    extra_rows, extra_cols = [], []
    for row, site in enumerate(site_of_row):
        for column in b.deployed_cols.get(int(site), ()):
            extra_rows.append(row)
            extra_cols.append(column)
    rows.block(
        "deployed",
        len(in_keys),
        np.concatenate([in_row, extra_rows]).astype(int),
        np.concatenate([x_index[head_site], extra_cols]).astype(int),
        np.concatenate([np.ones(n_in), -np.ones(len(extra_rows))]),
        -np.inf,
        0,
    )


def _ground_station_use(b: _Build, rows: RowBlocks) -> None:
    """Multi-GS: a session reaches (or leaves) a candidate GS only if the GS is used.

    ``sum of x into (out of) g <= sum_o z[g, o]`` per session and candidate GS ``g``; its
    radios' time shares are bounded by the same ``z``, so an unused candidate carries nothing
    even at the budget variant's smallest ``lambda``.
    """
    tables = b.tables
    candidate = _candidate_gs(tables)
    end = np.where(candidate[tables.arc_head], tables.arc_head, tables.arc_tail)
    touches = candidate[end]
    if not touches.any():
        return
    keys, key_row = np.unique(
        tables.arc_session[touches] * len(tables.kind) + end[touches], return_inverse=True
    )
    station_of_row = keys % len(tables.kind)
    extra_rows, extra_cols = [], []
    for row, station in enumerate(station_of_row):
        for variable in np.flatnonzero(tables.yaw_node == station):
            extra_rows.append(row)
            extra_cols.append(int(b.z_index[variable]))
    rows.block(
        "gs_used",
        len(keys),
        np.concatenate([key_row, extra_rows]).astype(int),
        np.concatenate([b.x_index[touches], extra_cols]).astype(int),
        np.concatenate([np.ones(int(touches.sum())), -np.ones(len(extra_rows))]),
        -np.inf,
        0,
    )


def _load_terms(b: _Build) -> tuple[np.ndarray, np.ndarray]:
    """Per arc, the column and coefficient of its load ``lambda * T_k x`` (negated)."""
    tables, variant, cols = b.tables, b.variant, b.cols
    demand = np.array([s.demand for s in tables.sessions])[tables.arc_session]
    if b.budget and not variant.splittable:
        assert cols.w is not None  # the budget variant has w columns unless splittable
        return np.arange(len(b.x_index)) + cols.w, -demand
    if b.budget:
        return b.x_index, -demand
    assert variant.target is not None  # not the budget variant
    return b.x_index, -variant.target * demand


def _capacity(b: _Build, rows: RowBlocks) -> None:
    """2. Capacity per link: ``sum C g >= lambda * sum_s T_s x_s`` (both directions)."""
    tables = b.tables
    load_cols, load_vals = _load_terms(b)
    rows.block(
        "capacity",
        len(tables.link_ends),
        np.concatenate([tables.combo_link, tables.arc_link]),
        np.concatenate([b.g_index, load_cols]),
        np.concatenate([tables.combo_capacity, load_vals]),
        0,
        np.inf,
    )


def _uplinks(b: _Build, rows: RowBlocks) -> None:
    """Multi-GS: the traffic a GS carries, ``lambda * sum T_k x``, is at most its uplink."""
    tables = b.tables
    limited = [
        (g, site.uplink) for g, site in enumerate(tables.instance.sites) if site.uplink is not None
    ]
    if not limited:
        return
    load_cols, load_vals = _load_terms(b)
    r, c, v = [], [], []
    for row, (station, _) in enumerate(limited):
        arcs = np.flatnonzero((tables.arc_head == station) | (tables.arc_tail == station))
        r += [row] * len(arcs)
        c += list(load_cols[arcs])
        v += list(-load_vals[arcs])
    rows.block("uplink", len(limited), r, c, v, -np.inf, [u for _, u in limited])


def _linearized_load(b: _Build, rows: RowBlocks) -> None:
    """4. The budget variant's McCormick envelope of ``w = lambda x`` for binary ``x``."""
    if not b.budget or b.variant.splittable:
        return
    cols, x_index = b.cols, b.x_index
    assert cols.w is not None  # the budget variant has w columns unless splittable
    n_x = len(x_index)
    w_index = np.arange(n_x) + cols.w
    r = np.arange(n_x)
    rows.block(
        "w_below_x",
        n_x,
        np.concatenate([r, r]),
        np.concatenate([w_index, x_index]),
        np.concatenate([np.ones(n_x), -np.ones(n_x)]),
        -np.inf,
        0,
    )
    rows.block(
        "w_below_lambda",
        n_x,
        np.concatenate([r, r]),
        np.concatenate([w_index, np.full(n_x, cols.lam)]),
        np.concatenate([np.ones(n_x), -np.ones(n_x)]),
        -np.inf,
        0,
    )
    rows.block(
        "w_above",
        n_x,
        np.concatenate([r, r, r]),
        np.concatenate([w_index, np.full(n_x, cols.lam), x_index]),
        np.concatenate([np.ones(n_x), -np.ones(n_x), -np.ones(n_x)]),
        -1,
        np.inf,
    )


def _radio_time_sharing(b: _Build, rows: RowBlocks) -> None:
    """3. Radio time-sharing: the ``g`` on a radio sum to at most the ``z`` of its yaw (or 1)."""
    tables = b.tables
    n_g = len(b.g_index)
    groups = len(tables.radio_node)
    has_yaw = tables.radio_yaw >= 0
    rows.block(
        "radio",
        groups,
        np.concatenate([tables.combo_radio_i, tables.combo_radio_j, np.flatnonzero(has_yaw)]),
        np.concatenate([b.g_index, b.g_index, b.z_index[tables.radio_yaw[has_yaw]]]),
        np.concatenate([np.ones(2 * n_g), -np.ones(int(has_yaw.sum()))]),
        -np.inf,
        np.where(has_yaw, 0.0, 1.0),
    )


def _aim(b: _Build, rows: RowBlocks) -> None:
    """Applications with two sessions (every one, when splittable) aim at one neighbour."""
    cols, tables, x_index = b.cols, b.tables, b.x_index
    if cols.v is None:
        return
    v_index = np.arange(len(cols.aim_app)) + cols.v
    apps, app_row = np.unique(cols.aim_app, return_inverse=True)
    rows.block("aim_once", len(apps), app_row, v_index, np.ones(len(v_index)), -np.inf, 1)
    lookup = {
        (int(a), int(e)): int(c)
        for a, e, c in zip(cols.aim_app, cols.aim_link, v_index, strict=True)
    }
    r, c, v = [], [], []
    count = 0
    for arc in range(len(x_index)):
        for end in (tables.arc_tail[arc], tables.arc_head[arc]):
            key = (int(end), int(tables.arc_link[arc]))
            if key in lookup:
                r += [count, count]
                c += [int(x_index[arc]), lookup[key]]
                v += [1.0, -1.0]
                count += 1
    rows.block("aim_arc", count, r, c, v, -np.inf, 0)


def _separation(b: _Build, rows: RowBlocks) -> None:
    """Relays closer than the safety distance exclude each other."""
    conflicts = b.tables.conflicts
    if not len(conflicts):
        return
    r, c = [], []
    for row, (p, q) in enumerate(conflicts):
        for site in (p, q):
            for column in b.deployed_cols.get(int(site), ()):
                r.append(row)
                c.append(column)
    rows.block("separation", len(conflicts), r, c, np.ones(len(r)), -np.inf, 1)


def _relay_count(
    b: _Build, rows: RowBlocks, relay_limit: int | None, relay_floor: int | None
) -> None:
    """The fleet, the budget and a relay limit cap the relays; a proven floor bounds them."""
    site_cols = b.z_index[b.site_z]
    ones = np.ones(len(site_cols))
    limit = fleet_limit(b.tables, b.variant, relay_limit)
    if limit is not None:
        rows.block("fleet", 1, np.zeros(len(site_cols)), site_cols, ones, -np.inf, limit)
    candidate_cols = b.z_index[b.candidate_z]
    if b.budget and b.variant.gs_cost > 0 and len(candidate_cols):
        assert b.variant.budget is not None  # the budget variant
        rows.block(
            "budget_with_gs",
            1,
            np.zeros(len(site_cols) + len(candidate_cols)),
            np.concatenate([site_cols, candidate_cols]),
            np.concatenate([ones, np.full(len(candidate_cols), b.variant.gs_cost)]),
            -np.inf,
            b.variant.budget,
        )
    if relay_floor is not None and not b.budget and relay_floor > 0:
        rows.block("relay floor", 1, np.zeros(len(site_cols)), site_cols, ones, relay_floor, np.inf)


def _candidate_gs(tables: Tables) -> np.ndarray:
    """Per node: whether it is a candidate GS (used or not, as the solution chooses)."""
    found = np.zeros(len(tables.kind), dtype=bool)
    found[tables.gs_nodes] = [not site.fixed for site in tables.instance.sites]
    return found


def _deployed_columns(tables: Tables, z_index: np.ndarray) -> dict[int, list[int]]:
    """Per site node, the z columns whose sum is its deployment u[p]."""
    found: dict[int, list[int]] = {}
    for variable, node in enumerate(tables.yaw_node):
        if tables.kind[node] == SITE:
            found.setdefault(int(node), []).append(int(z_index[variable]))
    return found
