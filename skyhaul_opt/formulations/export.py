"""Model export: readable variable names, and the map from names back to sites and yaws.

``--write-model model.mps`` (or ``.lp``) writes the exact MILP for another solver, and
``model.mps.map.json`` beside it: every variable's meaning (node names, site positions, yaws
in degrees, sessions), so that a solution found elsewhere can be read back.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

from skyhaul_opt.fileio import dumps_json
from skyhaul_opt.formulations.dcr_pyomo import node_names, yaw_labels
from skyhaul_opt.formulations.tables import Tables
from skyhaul_opt.mip.model import MatrixModel
from skyhaul_opt.safe_output import atomic_write_text


def column_names(tables: Tables, model: MatrixModel) -> list[str]:
    """Names of the matrix model's columns: ``z[i,o]``, ``x[k,i,j]``, ``g[i,o,j,p]``, ..."""
    node = node_names(tables)
    local = yaw_labels(tables)
    sessions = [s.id for s in tables.sessions]
    names = [f"z[{node[n]},{local[v]}]" for v, n in enumerate(tables.yaw_node)]
    arcs = [
        f"{sessions[s]},{node[t]},{node[h]}"
        for s, t, h in zip(tables.arc_session, tables.arc_tail, tables.arc_head, strict=True)
    ]
    names += [f"x[{a}]" for a in arcs]
    for e, yi, yj in zip(tables.combo_link, tables.combo_yaw_i, tables.combo_yaw_j, strict=True):
        i, j = tables.link_ends[e]
        names.append(
            f"g[{node[i]},{local[yi] if yi >= 0 else 0},{node[j]},{local[yj] if yj >= 0 else 0}]"
        )
    cols = model.columns
    if cols.lam is not None:
        names.append("lambda")
    if cols.w is not None:
        names += [f"w[{a}]" for a in arcs]
    if cols.v is not None:
        for app, link in zip(cols.aim_app, cols.aim_link, strict=True):
            i, j = tables.link_ends[link]
            names.append(f"v[{node[app]},{node[i]},{node[j]}]")
    return names


def row_names(model: MatrixModel) -> list[str]:
    """Names of the rows: the constraint family and the index within it."""
    names = [""] * model.shape[0]
    for block, (start, stop) in model.row_blocks.items():
        for k in range(start, stop):
            names[k] = f"{block}[{k - start}]"
    return names


def mapping_document(tables: Tables, model: MatrixModel | None = None) -> dict:
    """What every node, yaw and variable family of the model stands for."""
    node = node_names(tables)
    local = yaw_labels(tables)
    nodes = {}
    for n, name in enumerate(node):
        x, y = tables.positions[n]
        nodes[name] = {"kind": ("gs", "application", "site")[int(tables.kind[n])], "x": x, "y": y}
    yaws = {
        f"{node[n]},{local[v]}": math.degrees(float(tables.yaw_value[v]))
        for v, n in enumerate(tables.yaw_node)
    }
    document = {
        "instance": tables.instance.name,
        "objective": "min relays" if tables.target is not None else "max lambda",
        "target_lambda": tables.target,
        "variables": {
            "z[i,o]": "node i operates at yaw o (binary); yaw_deg[i,o] gives the yaw",
            "x[k,i,j]": "session k uses arc i -> j",
            "g[i,o,j,p]": "time share of link {i,j} with i at yaw o and j at yaw p",
            "lambda": "common satisfaction (budget variant)",
            "w[k,i,j]": "lambda * x[k,i,j] (budget variant, McCormick)",
            "v[a,i,j]": "application a aims along link {i,j}",
        },
        "nodes": nodes,
        "yaw_deg": yaws,
        "sessions": {
            s.id: {"demand_mbps": s.demand, "source": s.source, "sink": s.sink}
            for s in tables.sessions
        },
        "grid": tables.grid.record(),
    }
    if model is not None:
        document["columns"] = model.shape[1]
        document["rows"] = model.shape[0]
    return document


def write_mapping(path: str | os.PathLike[str], tables: Tables, model: MatrixModel | None) -> Path:
    """Write the mapping beside a model file; returns its path."""
    target = Path(f"{path}.map.json")
    atomic_write_text(target, dumps_json(mapping_document(tables, model)))
    return target
