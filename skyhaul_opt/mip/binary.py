"""Small all-binary minimization programs written row by row (grid Steiner, colouring).

The DCR model assembles its rows in vectorized blocks (:class:`~.model.RowBlocks`); the small
auxiliary programs read better one row at a time. Both end as a :class:`~.model.MatrixModel`
and are solved by :func:`~.highs.solve_matrix_model`.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np
from scipy.sparse import coo_matrix

from skyhaul_opt.mip.model import MatrixModel


class BinaryProgram:
    """``min cost x`` over binary ``x`` subject to rows added with :meth:`add`.

    Parameters
    ----------
    count
        Number of columns.
    """

    def __init__(self, count: int) -> None:
        self.count = count
        self.cost = np.zeros(count)
        self._rows: list[int] = []
        self._cols: list[int] = []
        self._vals: list[float] = []
        self._lower: list[float] = []
        self._upper: list[float] = []

    @property
    def rows(self) -> int:
        """Rows added so far."""
        return len(self._lower)

    def add(self, entries: Iterable[tuple[int, float]], lower: float, upper: float) -> None:
        """Add the row ``lower <= sum coefficient * x[column] <= upper``."""
        row = len(self._lower)
        for column, value in entries:
            self._rows.append(row)
            self._cols.append(int(column))
            self._vals.append(float(value))
        self._lower.append(lower)
        self._upper.append(upper)

    def model(self, columns: Any = None) -> MatrixModel:
        """The program as a :class:`MatrixModel` (``columns``: the caller's column layout)."""
        count = self.count
        matrix = coo_matrix((self._vals, (self._rows, self._cols)), shape=(self.rows, count))
        return MatrixModel(
            cost=self.cost,
            lower=np.zeros(count),
            upper=np.ones(count),
            integer=np.ones(count, dtype=bool),
            matrix=matrix.tocsc(),
            row_lower=np.array(self._lower, dtype=float),
            row_upper=np.array(self._upper, dtype=float),
            row_blocks={},
            sense="min",
            columns=columns,
        )
