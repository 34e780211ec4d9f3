"""Max-min fair satisfaction of sessions over time-shared radios, by progressive filling.

Each radio ``r`` time-shares its links, so with session ``k`` served at a fraction ``s_k`` of
its demand the radio is busy ``sum_k A[r, k] s_k`` of the time, where ``A[r, k]`` is the
session's demand times the sum of ``fraction / capacity`` over the radio's links on its
paths. Progressive filling raises all unfrozen sessions together by solving the LP

    max t  s.t.  A s <= 1,  s_k = t (k unfrozen),  s_k = s*_k (k frozen),  0 <= s <= 1

with HiGHS (``scipy.optimize.linprog``), then freezes every unfrozen session that reached 1
or crosses a saturated radio. ``A >= 0``, so a frozen session cannot be raised without
lowering one that is no better off, and each round freezes at least one session.

References
----------
D. Bertsekas, R. Gallager, *Data Networks*, 2nd ed., section 6.5.2 (max-min fairness).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog


def max_min_fair(load: np.ndarray, saturation_abs: float = 1e-9) -> np.ndarray:
    """Max-min fair satisfactions.

    Parameters
    ----------
    load
        ``A``, shape ``(radios, sessions)``: the air-time each session needs on each radio at
        full demand. Must be finite and non-negative.
    saturation_abs
        Slack below which a radio counts as saturated.

    Returns
    -------
    numpy.ndarray
        Satisfaction ``s_k`` in ``[0, 1]`` per session.
    """
    load = np.asarray(load, dtype=float)
    radios, sessions = load.shape
    level = np.zeros(sessions)
    frozen = np.zeros(sessions, dtype=bool)
    if sessions == 0:
        return level
    while not frozen.all():
        free = np.flatnonzero(~frozen)
        # variables: s_0..s_{K-1}, t
        cost = np.zeros(sessions + 1)
        cost[-1] = -1.0
        a_ub = np.hstack([load, np.zeros((radios, 1))])
        a_eq = np.zeros((len(free), sessions + 1))
        a_eq[np.arange(len(free)), free] = 1.0
        a_eq[:, -1] = -1.0
        bounds = [(level[k], level[k]) if frozen[k] else (0.0, 1.0) for k in range(sessions)]
        bounds.append((0.0, 1.0))
        result = linprog(
            cost,
            A_ub=a_ub if radios else None,
            b_ub=np.ones(radios) if radios else None,
            A_eq=a_eq,
            b_eq=np.zeros(len(free)),
            bounds=bounds,
            method="highs",
        )
        if result.status != 0:  # cannot happen for A >= 0 with feasible frozen levels
            raise RuntimeError(f"progressive filling LP failed: {result.message}")
        t = float(result.x[-1])
        level[free] = t
        slack = 1.0 - load @ level
        saturated = slack <= saturation_abs
        blocked = (load[saturated] > 0).any(axis=0) if radios else np.zeros(sessions, bool)
        newly = (~frozen) & (blocked | (level >= 1.0 - saturation_abs))
        if not newly.any():  # only reachable through LP round-off: stop at this level
            newly = ~frozen
        frozen |= newly
    return np.clip(level, 0.0, 1.0)
