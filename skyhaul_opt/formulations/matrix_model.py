"""The DCR MILP as sparse matrices (the fast build path), the same model as :mod:`.dcr_pyomo`.

Columns, in order: ``z`` (yaw variables), ``x`` (arcs), ``g`` (time shares of yaw
combinations), then, in the budget variant, ``lambda`` and (non-splittable) ``w = lambda x``,
then ``v`` (the aim of applications that have two sessions). Rows are the constraints of
DESIGN §3, listed in :mod:`.dcr_pyomo`'s docstring; each row block is assembled with numpy in
one go, so building costs milliseconds where a Pyomo build costs seconds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix, csc_matrix

from skyhaul_opt.formulations.kinds import GS, SITE
from skyhaul_opt.formulations.tables import Tables
from skyhaul_opt.formulations.variant import (
    ColumnLayout,
    Variant,
    fleet_limit,
    lambda_floor,
    layout_columns,
    terminals,
)


@dataclass
class MatrixModel:
    """A MILP ``min c x  s.t.  row_lower <= A x <= row_upper, lower <= x <= upper``."""

    columns: ColumnLayout
    cost: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    integer: np.ndarray
    matrix: csc_matrix
    row_lower: np.ndarray
    row_upper: np.ndarray
    row_blocks: dict[str, tuple[int, int]]
    sense: str  # "min" or "max" of the *reported* objective (HiGHS always minimizes cost)

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, columns)."""
        return self.matrix.shape


class _Rows:
    """Accumulates row blocks as COO triplets."""

    def __init__(self) -> None:
        self.rows: list[np.ndarray] = []
        self.cols: list[np.ndarray] = []
        self.vals: list[np.ndarray] = []
        self.lower: list[np.ndarray] = []
        self.upper: list[np.ndarray] = []
        self.count = 0
        self.blocks: dict[str, tuple[int, int]] = {}

    def block(self, name, count, rows, cols, vals, lower, upper) -> None:
        if count == 0:
            return
        self.blocks[name] = (self.count, self.count + count)
        self.rows.append(np.asarray(rows, dtype=np.int64) + self.count)
        self.cols.append(np.asarray(cols, dtype=np.int64))
        self.vals.append(np.asarray(vals, dtype=float))
        self.lower.append(np.broadcast_to(np.asarray(lower, dtype=float), (count,)).copy())
        self.upper.append(np.broadcast_to(np.asarray(upper, dtype=float), (count,)).copy())
        self.count += count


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
    cols = layout_columns(tables, variant)
    n_z, n_x, n_g = len(tables.yaw_node), len(tables.arc_session), len(tables.combo_link)
    kind = tables.kind
    site_z = kind[tables.yaw_node] == SITE
    budget = variant.target is None

    cost = np.zeros(cols.count)
    lower = np.zeros(cols.count)
    upper = np.ones(cols.count)
    integer = np.zeros(cols.count, dtype=bool)
    integer[cols.z : cols.z + n_z] = True
    integer[cols.x : cols.x + n_x] = not variant.splittable
    if cols.v is not None:
        integer[cols.v :] = True
    if budget:
        cost[cols.lam] = -1.0  # maximize lambda
        lower[cols.lam] = lambda_floor(tables)
    else:
        cost[cols.z : cols.z + n_z] = site_z.astype(float)  # minimize relays

    rows = _Rows()
    z_index = np.arange(n_z) + cols.z
    x_index = np.arange(n_x) + cols.x
    g_index = np.arange(n_g) + cols.g

    # GS yaw: exactly one (finite radios)
    gs_z = np.flatnonzero(kind[tables.yaw_node] == GS)
    if len(gs_z):
        rows.block("gs_yaw", 1, np.zeros(len(gs_z)), z_index[gs_z], np.ones(len(gs_z)), 1, 1)

    # one yaw per site
    sites_with_z, site_row = np.unique(tables.yaw_node[site_z], return_inverse=True)
    rows.block(
        "one_yaw",
        len(sites_with_z),
        site_row,
        z_index[site_z],
        np.ones(int(site_z.sum())),
        -np.inf,
        1,
    )
    deployed_cols = _deployed_columns(tables, z_index)

    # flow: leave the source, reach the sink, conserve at sites, enter each site at most once
    sources, sinks = terminals(tables)
    arc_s = tables.arc_session
    out_of_source = tables.arc_tail == sources[arc_s]
    into_sink = tables.arc_head == sinks[arc_s]
    sessions = len(tables.sessions)
    flow_rhs = 0.0 if (budget and variant.splittable) else 1.0
    for name, mask in (("leave_source", out_of_source), ("reach_sink", into_sink)):
        r = list(arc_s[mask])
        c = list(x_index[mask])
        v = [1.0] * len(r)
        if budget and variant.splittable:  # flows carry lambda of the demand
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
        for column in deployed_cols.get(int(site), ()):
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

    # capacity per link: sum C g >= lambda * sum_s T_s x_s (both directions)
    demand = np.array([s.demand for s in tables.sessions])[arc_s]
    if budget and not variant.splittable:
        load_cols = np.arange(n_x) + cols.w
        load_vals = -demand
    elif budget:
        load_cols, load_vals = x_index, -demand
    else:
        load_cols, load_vals = x_index, -variant.target * demand
    rows.block(
        "capacity",
        len(tables.link_ends),
        np.concatenate([tables.combo_link, tables.arc_link]),
        np.concatenate([g_index, load_cols]),
        np.concatenate([tables.combo_capacity, load_vals]),
        0,
        np.inf,
    )

    # McCormick envelope of w = lambda x for binary x
    if budget and not variant.splittable:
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

    # radio time sharing: sum of g on a radio <= z of its yaw (or 1)
    groups = len(tables.radio_node)
    has_yaw = tables.radio_yaw >= 0
    rows.block(
        "radio",
        groups,
        np.concatenate([tables.combo_radio_i, tables.combo_radio_j, np.flatnonzero(has_yaw)]),
        np.concatenate([g_index, g_index, z_index[tables.radio_yaw[has_yaw]]]),
        np.concatenate([np.ones(2 * n_g), -np.ones(int(has_yaw.sum()))]),
        -np.inf,
        np.where(has_yaw, 0.0, 1.0),
    )

    # applications with two sessions aim at one neighbour
    if cols.v is not None:
        v_index = np.arange(len(cols.aim_app)) + cols.v
        apps, app_row = np.unique(cols.aim_app, return_inverse=True)
        rows.block("aim_once", len(apps), app_row, v_index, np.ones(len(v_index)), -np.inf, 1)
        lookup = {
            (int(a), int(e)): int(c)
            for a, e, c in zip(cols.aim_app, cols.aim_link, v_index, strict=True)
        }
        r, c, v = [], [], []
        count = 0
        for arc in range(n_x):
            for end in (tables.arc_tail[arc], tables.arc_head[arc]):
                key = (int(end), int(tables.arc_link[arc]))
                if key in lookup:
                    r += [count, count]
                    c += [int(x_index[arc]), lookup[key]]
                    v += [1.0, -1.0]
                    count += 1
        rows.block("aim_arc", count, r, c, v, -np.inf, 0)

    # relays closer than the safety distance exclude each other
    if len(tables.conflicts):
        r, c = [], []
        for row, (p, q) in enumerate(tables.conflicts):
            for site in (p, q):
                for column in deployed_cols.get(int(site), ()):
                    r.append(row)
                    c.append(column)
        rows.block("separation", len(tables.conflicts), r, c, np.ones(len(r)), -np.inf, 1)

    # fleet size and budget
    limit = fleet_limit(tables, variant, relay_limit)
    if limit is not None:
        site_cols = z_index[site_z]
        rows.block(
            "fleet", 1, np.zeros(len(site_cols)), site_cols, np.ones(len(site_cols)), -np.inf, limit
        )

    if relay_floor is not None and not budget and relay_floor > 0:
        site_cols = z_index[site_z]
        rows.block(
            "relay floor",
            1,
            np.zeros(len(site_cols)),
            site_cols,
            np.ones(len(site_cols)),
            relay_floor,
            np.inf,
        )

    matrix = coo_matrix(
        (np.concatenate(rows.vals), (np.concatenate(rows.rows), np.concatenate(rows.cols))),
        shape=(rows.count, cols.count),
    ).tocsc()
    matrix.sum_duplicates()
    return MatrixModel(
        columns=cols,
        cost=cost,
        lower=lower,
        upper=upper,
        integer=integer,
        matrix=matrix,
        row_lower=np.concatenate(rows.lower),
        row_upper=np.concatenate(rows.upper),
        row_blocks=rows.blocks,
        sense="max" if budget else "min",
    )


def _deployed_columns(tables: Tables, z_index: np.ndarray) -> dict[int, list[int]]:
    """Per site node, the z columns whose sum is its deployment u[p]."""
    found: dict[int, list[int]] = {}
    for variable, node in enumerate(tables.yaw_node):
        if tables.kind[node] == SITE:
            found.setdefault(int(node), []).append(int(z_index[variable]))
    return found
