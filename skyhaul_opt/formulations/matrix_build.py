"""What every constraint family of the matrix DCR model needs: tables, variant, columns.

:class:`ModelBuild` carries the column indices of each variable family; the row families
live in :mod:`.matrix_flow_rows` (routing) and :mod:`.matrix_capacity_rows` (capacity and
time sharing), assembled by :func:`~.matrix_model.build_matrix_model`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skyhaul_opt.formulations.kinds import SITE
from skyhaul_opt.formulations.tables import Tables
from skyhaul_opt.formulations.variant import ColumnLayout, Variant


@dataclass(frozen=True)
class ModelBuild:
    """What every constraint family needs: the tables, the variant and the column indices."""

    tables: Tables
    variant: Variant
    cols: ColumnLayout
    z_index: np.ndarray
    x_index: np.ndarray
    g_index: np.ndarray
    site_z: np.ndarray  # which yaw variables belong to relay sites
    deployed_cols: dict[int, list[int]]  # per site / candidate GS node, the z of its use
    candidate_z: np.ndarray  # which yaw variables belong to candidate GS sites (their use)

    @property
    def budget(self) -> bool:
        """Whether this is the budget variant (``lambda`` a variable)."""
        return self.variant.target is None


def load_terms(b: ModelBuild) -> tuple[np.ndarray, np.ndarray]:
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


def candidate_gs(tables: Tables) -> np.ndarray:
    """Per node: whether it is a candidate GS (used or not, as the solution chooses)."""
    found = np.zeros(len(tables.kind), dtype=bool)
    found[tables.gs_nodes] = [not site.fixed for site in tables.instance.sites]
    return found


def deployed_columns(tables: Tables, z_index: np.ndarray) -> dict[int, list[int]]:
    """Per relay site or candidate GS node, the z columns whose sum is its use.

    For a site that is its deployment ``u[p]``; for a candidate GS, whether it is used.
    """
    candidate = candidate_gs(tables)
    found: dict[int, list[int]] = {}
    for variable, node in enumerate(tables.yaw_node):
        if tables.kind[node] == SITE or candidate[node]:
            found.setdefault(int(node), []).append(int(z_index[variable]))
    return found
