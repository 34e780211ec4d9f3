"""The DCR MILP as sparse matrices (the fast build path), the same model as :mod:`.dcr_pyomo`.

Columns, in order: ``z`` (yaw variables), ``x`` (arcs), ``g`` (time shares of yaw
combinations), then, in the budget variant, ``lambda`` and (non-splittable) ``w = lambda x``,
then ``v`` (the aim of applications that have two sessions). Rows are the constraints of
DESIGN §3, one helper per family (listed in :mod:`.dcr_pyomo`'s docstring; routing families in
:mod:`.matrix_flow_rows`, capacity families in :mod:`.matrix_capacity_rows`); each row block is
assembled with numpy in one go, so building costs milliseconds where a Pyomo build costs
seconds. The generic parts (the model, its row blocks, HiGHS) are in :mod:`skyhaul_opt.mip`.
"""

from __future__ import annotations

import numpy as np

from skyhaul_opt.formulations.kinds import GS, SITE
from skyhaul_opt.formulations.matrix_build import ModelBuild, candidate_gs, deployed_columns
from skyhaul_opt.formulations.matrix_capacity_rows import (
    capacity_rows,
    linearized_load_rows,
    radio_time_sharing_rows,
    uplink_rows,
)
from skyhaul_opt.formulations.matrix_flow_rows import (
    aim_rows,
    flow_rows,
    ground_station_use_rows,
    separation_rows,
)
from skyhaul_opt.formulations.tables import Tables
from skyhaul_opt.formulations.variant import Variant, fleet_limit, lambda_floor, layout_columns
from skyhaul_opt.mip.model import MatrixModel, RowBlocks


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
    build = ModelBuild(
        tables=tables,
        variant=variant,
        cols=cols,
        z_index=z_index,
        x_index=np.arange(n_x) + cols.x,
        g_index=np.arange(n_g) + cols.g,
        site_z=tables.kind[tables.yaw_node] == SITE,
        deployed_cols=deployed_columns(tables, z_index),
        candidate_z=candidate_gs(tables)[tables.yaw_node],
    )
    cost, lower, upper, integer = _objective(build)
    rows = RowBlocks()
    _yaw_choice(build, rows)
    flow_rows(build, rows)
    ground_station_use_rows(build, rows)
    capacity_rows(build, rows)
    uplink_rows(build, rows)
    linearized_load_rows(build, rows)
    radio_time_sharing_rows(build, rows)
    aim_rows(build, rows)
    separation_rows(build, rows)
    _relay_count(build, rows, relay_limit, relay_floor)
    return rows.model(cost, lower, upper, integer, "max" if build.budget else "min", cols)


def _objective(b: ModelBuild) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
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


def _yaw_choice(b: ModelBuild, rows: RowBlocks) -> None:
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


def _relay_count(
    b: ModelBuild, rows: RowBlocks, relay_limit: int | None, relay_floor: int | None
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
