"""Capacity rows of the matrix DCR model: links, uplinks, ``w = lambda x``, time sharing.

One function per constraint family of DESIGN §3 (named as in :mod:`.dcr_pyomo`).
"""

from __future__ import annotations

import numpy as np

from skyhaul_opt.formulations.matrix_build import ModelBuild, load_terms
from skyhaul_opt.mip.model import RowBlocks


def capacity_rows(b: ModelBuild, rows: RowBlocks) -> None:
    """2. Capacity per link: ``sum C g >= lambda * sum_s T_s x_s`` (both directions)."""
    tables = b.tables
    load_cols, load_vals = load_terms(b)
    rows.block(
        "capacity",
        len(tables.link_ends),
        np.concatenate([tables.combo_link, tables.arc_link]),
        np.concatenate([b.g_index, load_cols]),
        np.concatenate([tables.combo_capacity, load_vals]),
        0,
        np.inf,
    )


def uplink_rows(b: ModelBuild, rows: RowBlocks) -> None:
    """Multi-GS: the traffic a GS carries, ``lambda * sum T_k x``, is at most its uplink."""
    tables = b.tables
    limited = [
        (g, site.uplink) for g, site in enumerate(tables.instance.sites) if site.uplink is not None
    ]
    if not limited:
        return
    load_cols, load_vals = load_terms(b)
    r, c, v = [], [], []
    for row, (station, _) in enumerate(limited):
        arcs = np.flatnonzero((tables.arc_head == station) | (tables.arc_tail == station))
        r += [row] * len(arcs)
        c += list(load_cols[arcs])
        v += list(-load_vals[arcs])
    rows.block("uplink", len(limited), r, c, v, -np.inf, [u for _, u in limited])


def linearized_load_rows(b: ModelBuild, rows: RowBlocks) -> None:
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


def radio_time_sharing_rows(b: ModelBuild, rows: RowBlocks) -> None:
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
