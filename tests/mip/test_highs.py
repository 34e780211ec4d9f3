"""The HiGHS backend: thread counts may change between runs; objectives are trusted.

Solves keep working when runs ask for different thread counts, and the reported objective is
always the returned solution's (never a wrong "optimal").
"""

from __future__ import annotations

import numpy as np
import pytest

from skyhaul_opt.mip.binary import BinaryProgram
from skyhaul_opt.mip.highs import (
    UNPROVEN,
    SolverSettings,
    _trusted,
    solve_matrix_model,
)


def _cover_model():
    """min x0 + x1 + x2 with x0 + x1 >= 1, x1 + x2 >= 1: optimum 1 (x1)."""
    program = BinaryProgram(3)
    program.cost[:] = 1.0
    program.add([(0, 1.0), (1, 1.0)], 1, float("inf"))
    program.add([(1, 1.0), (2, 1.0)], 1, float("inf"))
    return program.model()


@pytest.mark.parametrize("sequence", [(None, 1), (1, None), (None, 2, 1), (2, 2, None)])
def test_changing_the_thread_count_between_runs_still_solves(sequence):
    """Runs with different thread counts, in any order, all reach the optimum.

    A default-threads run followed by a one-thread run used to leave HiGHS unable to solve
    (status 'notset'): the colouring MILP of a migration broke later MILP solves.
    """
    for threads in sequence:
        outcome = solve_matrix_model(_cover_model(), SolverSettings(threads=threads))
        assert outcome.status == "optimal" and outcome.objective == pytest.approx(1.0)


def test_an_objective_that_is_not_the_solutions_is_recomputed_and_unproven():
    """HiGHS saying "optimal, objective 0, bound 0" for a solution of cost 1 is not trusted.

    (Seen with a warm-started restricted DCR model; cf. ERGO-Code/HiGHS issue 2900.) The
    objective becomes the solution's cost and the status "unproven", with its gap.
    """
    model = _cover_model()
    values = np.array([1.0, 0.0, 1.0])  # feasible, cost 2
    status, objective, gap = _trusted(model, values, "optimal", 0.0, 0.0, 0.0, 1.0)
    assert (status, objective, gap) == (UNPROVEN, 2.0, 1.0)
    # an agreeing report is kept as it is
    assert _trusted(model, np.array([0.0, 1.0, 0.0]), "optimal", 1.0, 1.0, 0.0, 1.0) == (
        "optimal",
        1.0,
        0.0,
    )
