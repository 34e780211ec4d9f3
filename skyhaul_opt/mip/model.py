"""A MILP as sparse matrices, assembled from named row blocks.

``min c x  s.t.  row_lower <= A x <= row_upper, lower <= x <= upper``, some ``x`` integer. The
DCR formulation (:mod:`skyhaul_opt.formulations.matrix_model`), the grid Steiner bound and the
migration's colouring build one each, with column layouts of their own (``columns``), and
solve it with :func:`skyhaul_opt.mip.highs.solve_matrix_model`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.sparse import coo_matrix, csc_matrix


@dataclass
class MatrixModel:
    """A MILP ``min c x  s.t.  row_lower <= A x <= row_upper, lower <= x <= upper``.

    Attributes
    ----------
    cost, lower, upper, integer
        Per column: objective coefficient, bounds, integrality.
    matrix
        The constraint matrix (rows by columns).
    row_lower, row_upper
        Per row: bounds.
    row_blocks
        Each named block's rows, ``(first, end)``.
    sense
        ``"min"`` or ``"max"`` of the *reported* objective (HiGHS always minimizes ``cost``).
    columns
        The builder's column layout (where each variable family sits), or ``None``.
    """

    cost: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    integer: np.ndarray
    matrix: csc_matrix
    row_lower: np.ndarray
    row_upper: np.ndarray
    row_blocks: dict[str, tuple[int, int]]
    sense: str = "min"
    columns: Any = None

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, columns)."""
        return self.matrix.shape


class RowBlocks:
    """Accumulates named row blocks as COO triplets, then the model they make."""

    def __init__(self) -> None:
        self.rows: list[np.ndarray] = []
        self.cols: list[np.ndarray] = []
        self.vals: list[np.ndarray] = []
        self.lower: list[np.ndarray] = []
        self.upper: list[np.ndarray] = []
        self.count = 0
        self.blocks: dict[str, tuple[int, int]] = {}

    def block(self, name: str, count: int, rows, cols, vals, lower, upper) -> None:
        """Add ``count`` rows: entries ``(rows[e], cols[e], vals[e])``, rows local to the block.

        ``lower`` and ``upper`` are the rows' bounds (a number or one per row). A block of no
        rows adds nothing.
        """
        if count == 0:
            return
        self.blocks[name] = (self.count, self.count + count)
        self.rows.append(np.asarray(rows, dtype=np.int64) + self.count)
        self.cols.append(np.asarray(cols, dtype=np.int64))
        self.vals.append(np.asarray(vals, dtype=float))
        self.lower.append(np.broadcast_to(np.asarray(lower, dtype=float), (count,)).copy())
        self.upper.append(np.broadcast_to(np.asarray(upper, dtype=float), (count,)).copy())
        self.count += count

    def model(
        self,
        cost: np.ndarray,
        lower: np.ndarray,
        upper: np.ndarray,
        integer: np.ndarray,
        sense: str = "min",
        columns: Any = None,
    ) -> MatrixModel:
        """The model of these rows over ``len(cost)`` columns (duplicate entries summed)."""
        empty = np.zeros(0)
        matrix = coo_matrix(
            (
                np.concatenate(self.vals) if self.vals else empty,
                (
                    np.concatenate(self.rows) if self.rows else empty.astype(np.int64),
                    np.concatenate(self.cols) if self.cols else empty.astype(np.int64),
                ),
            ),
            shape=(self.count, len(cost)),
        ).tocsc()
        matrix.sum_duplicates()
        return MatrixModel(
            cost=cost,
            lower=lower,
            upper=upper,
            integer=integer,
            matrix=matrix,
            row_lower=np.concatenate(self.lower) if self.lower else empty,
            row_upper=np.concatenate(self.upper) if self.upper else empty,
            row_blocks=dict(self.blocks),
            sense=sense,
            columns=columns,
        )
