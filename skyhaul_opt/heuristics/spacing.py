"""Keeping relays the safety distance apart while chains and trees are laid out."""

from __future__ import annotations

import numpy as np


def make_room(point: np.ndarray, placed: np.ndarray, safety: float) -> np.ndarray:
    """Move a relay away from the UAVs placed before it, to keep the safety distance.

    Chains (or tree edges) towards applications on similar bearings run side by side and can
    put relays a few metres apart; a step of about the safety distance changes the links little
    (the verifier then checks them) and keeps the UAVs apart.

    Parameters
    ----------
    point
        Where the relay would go, ``(x, y)``.
    placed
        Positions already taken, shape ``(n, 2)``.
    safety
        The safety distance (m).

    Returns
    -------
    numpy.ndarray
        The point, moved if it was too close (at most eight steps).
    """
    margin = 1.05 * safety
    for _ in range(8):
        gaps = np.hypot(placed[:, 0] - point[0], placed[:, 1] - point[1])
        k = int(np.argmin(gaps))
        if gaps[k] >= margin:
            return point
        away = point - placed[k]
        norm = float(np.hypot(*away))
        if norm < 1e-9:  # on top of it: step perpendicular to the ray from the GS
            away = np.array([-point[1], point[0]])
            norm = float(np.hypot(*away)) or 1.0
        point = placed[k] + away / norm * margin
    return point
