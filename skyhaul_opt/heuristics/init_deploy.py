"""Init_Deploy (DESIGN §5): hop lengths of the sessions in one GS sector, sharing its radio.

For GS yaw ``phi`` and sector ``m`` with sessions ``k`` (distance ``r_k``, load ``T_k``, first
hop ``alpha_k`` off the sector's boresight), the paper solves::

    min sum_k ceil(r_k / h_k)   s.t.  gamma_k Cap_k(h_k) >= T_k,  sum_k gamma_k <= 1

Relaxing the ceiling gives the convex program (``a < 0`` makes ``Cap_k`` concave in ``h``)::

    min sum_k w_k / h_k   s.t.  sum_k T_k / Cap_k(h_k) <= 1,   h_min <= h_k <= h_max,k

with ``w_k = r_k / cos(delta)`` for zig-zag chains (:mod:`.zigzag`) and ``h_max,k`` the
aligned range carrying ``T_k`` (every later hop is aligned). This module solves it exactly by a
1-D search on the Lagrange multiplier ``mu`` of the sharing constraint: at the optimum each
``h_k`` solves ``w_k Cap_k^2 / (T_k h_k^2 (-Cap_k')) = mu`` (the left side falls with ``h``),
and ``sum_k T_k / Cap_k(h_k(mu))`` falls with ``mu``: safeguarded Newton steps on ``log mu``
outside, on each ``h_k`` inside. The cvxpy + Clarabel form of the same
program, :func:`skyhaul_opt.formulations.init_deploy_cvx.relax_cvx`, is the reference the
tests compare against, and a user's choice (``init_deploy="convex"`` of the radial methods):
:func:`relaxation_solver` makes it the one the sector planner calls during a run.

References
----------
R. K. Sheshadri et al., "SkyHaul", section "SkyHaul Design", Init_Deploy.
"""

from __future__ import annotations

import contextlib
import contextvars
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from skyhaul_opt.capacity.profile import RadioProfile

_DEG = 180.0 / math.pi
_INNER_STEPS = 100


@dataclass(frozen=True)
class FirstHops:
    """The first hops of the sessions in one sector: ``Cap_k(h)`` and the relaxation's data.

    Attributes
    ----------
    weight
        ``w_k``: hops per metre of hop length (``r_k / cos(delta)``).
    load
        ``T_k`` (Mbps, already scaled by the target lambda).
    alpha
        Off-boresight angle of the first hop at the GS radio (radians).
    longest
        ``h_max,k``: the longest hop allowed.
    """

    weight: np.ndarray
    load: np.ndarray
    alpha: np.ndarray
    longest: np.ndarray
    profile: RadioProfile

    def coefficients(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``Cap_k(h) = A h^2 + B_k h + D_k`` before threshold and cap (relay end aligned)."""
        p = self.profile
        u = np.abs(self.alpha) * _DEG
        return (
            np.full_like(u, p.a),
            p.d + p.c * u,
            p.f + p.b * u * u + p.e * u,
        )

    def capacity(self, h: np.ndarray) -> np.ndarray:
        """Capacity of each first hop at length ``h`` (threshold and cap applied)."""
        a, b, d = self.coefficients()
        return self.profile.clip(a * h * h + b * h + d)

    def share(self, h: np.ndarray) -> np.ndarray:
        """GS radio time each session needs: ``T_k / Cap_k(h_k)`` (inf without a link)."""
        capacity = self.capacity(h)
        with np.errstate(divide="ignore"):
            return np.where(capacity > 0, self.load / np.where(capacity > 0, capacity, 1), np.inf)


def relax(hops: FirstHops, shortest: float, margin: float = 0.0) -> np.ndarray | None:
    """Solve the convex relaxation exactly by the multiplier search.

    Parameters
    ----------
    hops
        The sector's first hops.
    shortest
        ``h_min``, the shortest hop considered (e.g. the safety distance).
    margin
        Capacity (Mbps) every first hop keeps above ``max(T_k, threshold)`` when it is as long
        as it may be; 0 gives the program exactly (the cvxpy reference's), the sector planner
        passes :data:`skyhaul_opt.margins.CAPACITY_MARGIN_MBPS` so that no first hop ends on
        the threshold edge.

    Returns
    -------
    numpy.ndarray or None
        The optimal hop lengths, or ``None`` when even the shortest first hops overload the
        GS radio.
    """
    a, b, d = hops.coefficients()
    # a first hop must carry its load on its own: no longer than where Cap_k(h) = T_k (with the
    # margin on top)
    need = np.maximum(hops.load, hops.profile.threshold) + margin
    with np.errstate(invalid="ignore"):
        disc = b * b - 4 * a * (d - need)
        reach = np.where(disc >= 0, (-b - np.sqrt(np.maximum(disc, 0))) / (2 * a), -np.inf)
    if np.any(reach < shortest):
        return None
    longest = np.minimum(np.maximum(hops.longest, shortest), reach)
    if hops.share(longest).sum() <= 1.0:
        return longest
    low = np.full_like(longest, shortest)
    if not np.isfinite(hops.share(low)).all() or hops.share(low).sum() > 1.0:
        return None
    # below h_cap the cap binds (capacity flat): no optimum lies there, the search starts above
    with np.errstate(invalid="ignore"):
        disc = b * b - 4 * a * (d - hops.profile.cap)
        h_cap = np.where(disc > 0, (-b - np.sqrt(np.maximum(disc, 0))) / (2 * a), 0.0)
    # with a positive linear term the capacity first grows with distance: below its peak a
    # longer hop is better on both counts, so no optimum lies there either (and -C' < 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        # a micrometre past the peak, where -C' > 0 (at the peak itself log(-C') is -inf)
        peak = np.where((b > 0) & (a < 0), -b / (2 * a) + 1e-6, 0.0) * np.ones_like(longest)
    start = np.clip(np.maximum.reduce([low, h_cap, peak]), low, longest)

    log_weight, log_load = np.log(hops.weight), np.log(hops.load)  # the same at every h

    def log_level(h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``log(w C^2 / (T h^2 S))`` with ``S = -C'``, and its derivative (negative)."""
        capacity = a * h * h + b * h + d
        slope = -(2 * a * h + b)
        value = log_weight + 2 * np.log(capacity) - log_load
        value = value - 2 * np.log(h) - np.log(slope)
        return value, -2 * slope / capacity - 2 / h + 2 * a / slope

    top, _ = log_level(longest)
    bottom, _ = log_level(start)

    guess = [0.5 * (start + longest)]

    def lengths(t: float) -> tuple[np.ndarray, float]:
        """Hop lengths at multiplier ``exp(t)``, and ``d sum(shares) / dt`` there."""
        lo, hi = start.copy(), longest.copy()
        h = np.clip(guess[0], lo, hi)  # warm start from the previous multiplier
        active = (top < t) & (bottom > t)  # the others sit at a bound
        for _ in range(_INNER_STEPS):
            value, derivative = log_level(h)
            lo = np.where(value > t, h, lo)  # the level falls with h
            hi = np.where(value > t, hi, h)
            step = h - (value - t) / derivative
            inside = (step > lo) & (step < hi)
            new = np.where(inside, step, 0.5 * (lo + hi))
            done = np.all(np.abs(new - h)[active] <= 1e-10 * h[active])
            h = new
            if done:
                break
        h = np.where(top >= t, longest, h)
        h = np.where(bottom <= t, start, h)
        guess[0] = h
        # d share_k / dt = (d share_k / dh) (dh / dt) = (T S / C^2) / (d log level / dh)
        capacity = a * h * h + b * h + d
        slope = -(2 * a * h + b)
        _, derivative = log_level(h)
        rate = np.where(active, hops.load * slope / capacity**2 / derivative, 0.0)
        return h, float(rate.sum())

    # the multiplier lies between the smallest level at the longest hops and the largest at
    # the shortest ones; a safeguarded Newton iteration on t = log(mu) finds it
    finite = np.isfinite(bottom)
    lo_t = float(np.min(top)) - 1.0
    hi_t = float(np.max(bottom[finite])) + 1.0 if finite.any() else lo_t + 60.0
    h, _ = lengths(hi_t)
    if hops.share(h).sum() > 1.0:
        return start
    h, _ = lengths(lo_t)
    if hops.share(h).sum() <= 1.0:
        return longest
    t = 0.5 * (lo_t + hi_t)
    for _ in range(200):
        h, rate = lengths(t)
        excess = float(hops.share(h).sum() - 1.0)
        if abs(excess) <= 1e-12:
            break
        if excess > 0:
            lo_t = t  # shares too large: a larger multiplier shortens the hops
        else:
            hi_t = t
        step = t - excess / rate if rate < 0 else math.nan
        t = step if lo_t < step < hi_t else 0.5 * (lo_t + hi_t)
        if hi_t - lo_t <= 1e-10:
            h, _ = lengths(hi_t)
            break
    # the last step can leave the constraint a hair above 1: step inwards
    for _ in range(1000):
        if hops.share(h).sum() <= 1.0 + 1e-12:
            break
        h = np.maximum(low, h * (1 - 1e-9))
    return h


def relaxed_hops(hops: FirstHops, h: np.ndarray) -> float:
    """The relaxation's objective ``sum_k w_k / h_k`` (fractional hop count)."""
    return float(np.sum(hops.weight / h))


Relaxation = Callable[[FirstHops, float, float], np.ndarray | None]
"""A solver of the relaxation: ``(hops, shortest, margin)`` -> hop lengths or ``None``."""

# a context variable, like numpy's errstate: the solver of the run in progress, without
# threading it through every radial function; each thread and task has its own
_SOLVER: contextvars.ContextVar[Relaxation] = contextvars.ContextVar(
    "skyhaul_opt.init_deploy", default=relax
)


def current_relaxation() -> Relaxation:
    """The relaxation solver the sector planner calls now (:func:`relax` unless changed)."""
    return _SOLVER.get()


@contextlib.contextmanager
def relaxation_solver(solver: Relaxation) -> Iterator[None]:
    """Make ``solver`` the relaxation solver inside the ``with`` block (this thread only).

    Examples
    --------
    >>> from skyhaul_opt.heuristics.init_deploy import current_relaxation, relax
    >>> with relaxation_solver(relax):
    ...     current_relaxation() is relax
    True
    """
    token = _SOLVER.set(solver)
    try:
        yield
    finally:
        _SOLVER.reset(token)
