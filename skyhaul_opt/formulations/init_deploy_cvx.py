"""Init_Deploy's convex relaxation in cvxpy (Clarabel): the reference for the fast solver.

The program (DESIGN §5)::

    min sum_k w_k inv_pos(h_k)
    s.t. sum_k T_k inv_pos(min(Cap_k(h_k), cap)) <= 1,   h_min <= h_k <= h_max,k

is DCP: ``Cap_k(h) = a h^2 + B_k h + D_k`` with ``a < 0`` is concave, so is its minimum with the
cap, and ``inv_pos`` of a concave expression is convex. The toolkit solves it with the exact
multiplier search of :func:`skyhaul_opt.heuristics.init_deploy.relax`; the tests check that both
agree.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from skyhaul_opt.heuristics.init_deploy import FirstHops


def relax_cvx(hops: FirstHops, shortest: float) -> np.ndarray | None:
    """Solve the relaxation with cvxpy + Clarabel; ``None`` when infeasible."""
    a, b, d = hops.coefficients()
    longest = np.maximum(hops.longest, shortest)
    h = cp.Variable(len(longest))
    raw = cp.multiply(a, cp.square(h)) + cp.multiply(b, h) + d
    capacity = cp.minimum(raw, hops.profile.cap)
    constraints = [
        cp.sum(cp.multiply(hops.load, cp.inv_pos(capacity))) <= 1,
        h >= shortest,
        h <= longest,
        raw >= hops.profile.threshold,
    ]
    problem = cp.Problem(cp.Minimize(cp.sum(cp.multiply(hops.weight, cp.inv_pos(h)))), constraints)
    problem.solve(solver=cp.CLARABEL)
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        return None
    return np.clip(np.asarray(h.value, dtype=float), shortest, longest)
