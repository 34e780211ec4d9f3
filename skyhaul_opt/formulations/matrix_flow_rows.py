"""Routing rows of the matrix DCR model: flow, deployment, GS use, aim and separation.

One function per constraint family of DESIGN §3 (named as in :mod:`.dcr_pyomo`).
"""

from __future__ import annotations

import numpy as np

from skyhaul_opt.formulations.kinds import SITE
from skyhaul_opt.formulations.matrix_build import ModelBuild, candidate_gs
from skyhaul_opt.formulations.variant import at_terminal, terminals
from skyhaul_opt.mip.model import RowBlocks


def flow_rows(b: ModelBuild, rows: RowBlocks) -> None:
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
    _use_rows(b, rows, "deployed", head_site, tables.arc_head)


def ground_station_use_rows(b: ModelBuild, rows: RowBlocks) -> None:
    """Multi-GS: a session reaches (or leaves) a candidate GS only if the GS is used.

    ``sum of x into (out of) g <= sum_o z[g, o]`` per session and candidate GS ``g``; its
    radios' time shares are bounded by the same ``z``, so an unused candidate carries nothing
    even at the budget variant's smallest ``lambda``.
    """
    tables = b.tables
    candidate = candidate_gs(tables)
    end = np.where(candidate[tables.arc_head], tables.arc_head, tables.arc_tail)
    touches = candidate[end]
    if not touches.any():
        return
    _use_rows(b, rows, "gs_used", touches, end)


def aim_rows(b: ModelBuild, rows: RowBlocks) -> None:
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


def separation_rows(b: ModelBuild, rows: RowBlocks) -> None:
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


def _use_rows(
    b: ModelBuild, rows: RowBlocks, name: str, arcs: np.ndarray, node: np.ndarray
) -> None:
    """``sum of x[k, a] <= sum_o z[p, o]`` per session ``k`` and node ``p`` of the arcs ``a``.

    ``arcs`` masks the arcs, ``node`` gives each arc's node ``p`` (a relay site it enters, or
    the candidate GS it reaches or leaves); the right side is that node's use
    (``b.deployed_cols``).
    """
    tables = b.tables
    n = len(tables.kind)
    keys, key_row = np.unique(tables.arc_session[arcs] * n + node[arcs], return_inverse=True)
    extra_rows, extra_cols = [], []
    for row, used in enumerate(keys % n):
        for column in b.deployed_cols.get(int(used), ()):
            extra_rows.append(row)
            extra_cols.append(column)
    rows.block(
        name,
        len(keys),
        np.concatenate([key_row, extra_rows]).astype(int),
        np.concatenate([b.x_index[arcs], extra_cols]).astype(int),
        np.concatenate([np.ones(int(arcs.sum())), -np.ones(len(extra_rows))]),
        -np.inf,
        0,
    )
