"""The highest reachable ``lambda`` when the target is not: a bisection on the target.

A chain heuristic that cannot reach its target (no GS yaw gives chains that carry every
session) still has a configuration at a lower satisfaction. :func:`highest_reachable` bisects
the target between 0 and the smaller of the target and the rigorous GS capacity bound
(:func:`skyhaul_opt.bounds.gs_capacity_bound`), asking only whether *some* configuration is
found at each level (the cheap question); the caller then plans its fewest-relay
configuration at the level found. The result is within ``tolerance`` of the highest level at
which the method finds a configuration (assuming that success is monotone in the target, as
it is for chains whose loads scale with it), not of the problem's optimum.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

from skyhaul_opt.heuristics.clock import RunClock

T = TypeVar("T")

#: Width of the final bracket on ``lambda``.
LAMBDA_TOLERANCE = 2e-2


def highest_reachable(
    found_at: Callable[[float], T | None],
    high: float,
    clock: RunClock,
    tolerance: float = LAMBDA_TOLERANCE,
    label: str = "highest lambda",
) -> tuple[float, T] | None:
    """The highest level in ``(0, high)`` at which ``found_at`` finds something, and that.

    Parameters
    ----------
    found_at
        Runs the method at a target level; ``None`` when it finds nothing there.
    high
        A level known (or bound) to be out of reach.
    clock
        At its limit the bisection stops with the best level found so far.
    tolerance
        Width of the final bracket.
    label
        What the progress lines call the search.

    Returns
    -------
    tuple or None
        ``(level, what was found there)``; ``None`` when nothing is found even at the
        lowest level tried.
    """
    low, best = 0.0, None
    while high - low > tolerance:
        if best is not None and clock.expired():
            break
        middle = 0.5 * (low + high)
        if clock.due():
            clock.report(f"{label} in [{low:.3f}, {high:.3f}]")
        found = found_at(middle)
        if found is None:
            high = middle
        else:
            low, best = middle, (middle, found)
    if best is None and low == 0.0:
        floor = min(tolerance, high) / 2
        found = found_at(floor)
        return None if found is None else (floor, found)
    return best
