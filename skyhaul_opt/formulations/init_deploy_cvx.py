"""Init_Deploy's convex relaxation in cvxpy (Clarabel): the reference for the fast solver.

The program (DESIGN §5)::

    min sum_k w_k inv_pos(h_k)
    s.t. sum_k T_k inv_pos(min(Cap_k(h_k), cap)) <= 1,   h_min <= h_k <= h_max,k,
         Cap_k(h_k) >= max(T_k, threshold) + margin

is DCP: ``Cap_k(h) = a h^2 + B_k h + D_k`` with ``a < 0`` is concave, so is its minimum with the
cap, and ``inv_pos`` of a concave expression is convex. The toolkit solves it with the exact
multiplier search of :func:`skyhaul_opt.heuristics.init_deploy.relax` by default; the tests check
that both agree, and ``init_deploy="convex"`` (two-step, air-part, maxcap) runs this one instead.
"""

from __future__ import annotations

import warnings

import cvxpy as cp
import numpy as np

from skyhaul_opt.heuristics.init_deploy import FirstHops


def relax_cvx(hops: FirstHops, shortest: float, margin: float = 0.0) -> np.ndarray | None:
    """Solve the relaxation with cvxpy + Clarabel.

    Parameters
    ----------
    hops
        The sector's first hops.
    shortest
        ``h_min``, the shortest hop considered.
    margin
        Capacity (Mbps) each first hop keeps above ``max(T_k, threshold)``, as in
        :func:`skyhaul_opt.heuristics.init_deploy.relax` (0: the program exactly).

    Returns
    -------
    numpy.ndarray or None
        The hop lengths, or ``None`` when the program is infeasible.
    """
    a, b, d = hops.coefficients()
    need = np.maximum(hops.load, hops.profile.threshold) + margin
    longest = np.maximum(hops.longest, shortest)
    h = cp.Variable(len(longest))
    raw = cp.multiply(a, cp.square(h)) + cp.multiply(b, h) + d
    capacity = cp.minimum(raw, hops.profile.cap)
    constraints = [
        cp.sum(cp.multiply(hops.load, cp.inv_pos(capacity))) <= 1,
        h >= shortest,
        h <= longest,
        raw >= need,
    ]
    problem = cp.Problem(cp.Minimize(cp.sum(cp.multiply(hops.weight, cp.inv_pos(h)))), constraints)
    with warnings.catch_warnings():
        # an inaccurate optimum is accepted (the planner checks and repairs every rounded
        # plan), so cvxpy's warning about it is not the user's business
        warnings.filterwarnings("ignore", message="Solution may be inaccurate")
        problem.solve(solver=cp.CLARABEL)
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        return None
    return np.clip(np.asarray(h.value, dtype=float), shortest, longest)
