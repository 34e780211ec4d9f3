"""The HiGHS backend: solves keep working when runs ask for different thread counts."""

from __future__ import annotations

import pytest

from skyhaul_opt.formulations.binary_program import BinaryProgram
from skyhaul_opt.formulations.highs_backend import SolverSettings, solve_matrix_model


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
