"""Solve_Orient: the yaw of one UAV that best serves its neighbours (DESIGN §4).

For a UAV ``l`` at a fixed position with neighbours ``b``, fixed neighbour yaws (so fixed
off-boresight angles at the neighbours' ends) and a load ``T_b`` on each link, choose the yaw
and the time shares that maximize the worst sector's satisfaction. For a fixed yaw the
problem separates by sector; in sector ``m`` with neighbours ``S_m``::

    max lambda  s.t.  gamma_b C_b >= lambda T_b,  sum_b gamma_b <= 1
    =>  lambda_m = 1 / sum_{b in S_m} T_b / C_b,   gamma_b = lambda_m T_b / C_b

(infinite for an empty sector). The paper prints ``prod(T/C) / sum_b prod(T/C) / (T_b/C_b)``,
which equals ``1 / sum_b C_b / T_b``: the fractions are inverted (see docs/errata.md).

The yaw is ``argmax min_m lambda_m`` over ``[0, period)``, maximized exactly: sector
memberships change only where a neighbour crosses a sector boundary, and ``|alpha|`` has a
kink where a neighbour crosses a boresight. Between consecutive breakpoints each capacity is a
concave quadratic in the yaw (for ``b <= 0``, true of every profile fitted to a main lobe), so
``max_m sum T_b / C_b`` is convex on the interval where all links exist. That interval is found
in closed form and the convex function minimized with a bounded Brent search; the global
maximum is the best interval optimum. Profiles with ``b > 0`` fall back to dense sampling and a
local refinement.

References
----------
R. K. Sheshadri et al., "SkyHaul", section "SkyHaul Design", Solve_Orient.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import minimize_scalar

from skyhaul_opt.capacity.profile import RadioProfile
from skyhaul_opt.geometry import sector_boundaries, serving_radio
from skyhaul_opt.instance.model import RadioLayout

_DEG = 180.0 / math.pi
YAW_ATOL = 1e-10
_FALLBACK_SAMPLES = 64


@dataclass(frozen=True)
class Orientation:
    """A yaw for one UAV and what it gives each neighbour.

    Attributes
    ----------
    yaw
        The yaw, radians, in ``[0, period)``.
    lam
        ``min_m lambda_m``: the worst sector's satisfaction (may exceed 1; ``inf`` without
        neighbours).
    radio
        Serving radio per neighbour (``-1`` for a dedicated radio of an unlimited layout).
    alpha
        Off-boresight angle at this UAV per neighbour, radians.
    capacity
        Link capacity per neighbour, Mbps.
    time_share
        ``gamma_b``: the fraction of its radio's time each link gets.
    """

    yaw: float
    lam: float
    radio: np.ndarray = field(repr=False)
    alpha: np.ndarray = field(repr=False)
    capacity: np.ndarray = field(repr=False)
    time_share: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class _Neighbourhood:
    layout: RadioLayout
    profile: RadioProfile
    bearings: np.ndarray  # from the UAV to each neighbour
    distances: np.ndarray
    far_alpha: np.ndarray  # off-boresight at the neighbours' ends
    loads: np.ndarray

    def links(self, yaws: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Radio, alpha and capacity, shape ``(len(yaws), N)``."""
        if self.layout.unlimited:
            shape = (len(yaws), len(self.bearings))
            radio = np.full(shape, -1)
            alpha = np.zeros(shape)
        else:
            radio, alpha = serving_radio(
                self.bearings[None, :], yaws[:, None], self.layout.offsets_array
            )
        capacity = self.profile.capacity(self.distances[None, :], alpha, self.far_alpha[None, :])
        return radio, alpha, capacity

    def lam(self, yaws: np.ndarray) -> np.ndarray:
        """``min_m lambda_m`` for each yaw."""
        radio, _, capacity = self.links(yaws)
        return _worst_sector(radio, capacity, self.loads)[0]


def _worst_sector(
    radio: np.ndarray, capacity: np.ndarray, loads: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``min_m lambda_m`` per row, and each neighbour's own sector lambda."""
    with np.errstate(divide="ignore"):
        ratio = np.where(capacity > 0, loads / np.where(capacity > 0, capacity, 1.0), np.inf)
    own = np.empty_like(ratio)
    for m in np.unique(radio):
        in_sector = radio == m
        if m < 0:  # dedicated radios: each link is its own sector
            own = np.where(in_sector, ratio, own)
            continue
        total = np.where(in_sector, ratio, 0.0).sum(axis=-1, keepdims=True)
        own = np.where(in_sector, total, own)
    with np.errstate(divide="ignore"):
        own_lambda = 1.0 / own
    worst = own_lambda.min(axis=-1) if own_lambda.shape[-1] else np.full(len(radio), np.inf)
    return worst, own_lambda


def orientation_lambda(
    yaws: ArrayLike,
    position: ArrayLike,
    layout: RadioLayout,
    neighbours: ArrayLike,
    far_alpha: ArrayLike,
    loads: ArrayLike,
    profile: RadioProfile,
) -> np.ndarray:
    """``min_m lambda_m`` of a UAV at each of the given yaws (vectorized over yaws).

    Parameters are those of :func:`solve_orient`, with ``yaws`` an array of yaws (radians).
    """
    hood = _neighbourhood(position, layout, neighbours, far_alpha, loads, profile)
    return hood.lam(np.atleast_1d(np.asarray(yaws, dtype=float)))


def evaluate_orientation(
    yaw: float,
    position: ArrayLike,
    layout: RadioLayout,
    neighbours: ArrayLike,
    far_alpha: ArrayLike,
    loads: ArrayLike,
    profile: RadioProfile,
) -> Orientation:
    """The closed-form solution of Solve_Orient at a fixed yaw."""
    hood = _neighbourhood(position, layout, neighbours, far_alpha, loads, profile)
    return _orientation(hood, yaw)


def solve_orient(
    position: ArrayLike,
    layout: RadioLayout,
    neighbours: ArrayLike,
    far_alpha: ArrayLike,
    loads: ArrayLike,
    profile: RadioProfile,
) -> Orientation:
    """Yaw and time shares that maximize the worst sector's satisfaction.

    Parameters
    ----------
    position
        ``(x, y)`` of the UAV.
    layout
        Its radios.
    neighbours
        Neighbour positions, shape ``(N, 2)``.
    far_alpha
        Off-boresight angle at each neighbour's end (radians), fixed by its yaw.
    loads
        Traffic on each link (Mbps), both directions summed.
    profile
        The capacity model.

    Returns
    -------
    Orientation
        The optimal yaw in ``[0, period)``; ties go to the smallest yaw.
    """
    hood = _neighbourhood(position, layout, neighbours, far_alpha, loads, profile)
    if layout.unlimited or len(hood.bearings) == 0:
        return _orientation(hood, 0.0)
    period = layout.period
    points = _breakpoints(hood, period)
    best_yaw, best_lam = 0.0, -1.0
    for low, high in itertools.pairwise(points):
        if high - low <= 0:
            continue
        yaw, lam = _interval_optimum(hood, low, high)
        if lam > best_lam * (1 + 1e-12) + 1e-15:
            best_yaw, best_lam = yaw, lam
    return _orientation(hood, best_yaw % period)


def _neighbourhood(position, layout, neighbours, far_alpha, loads, profile) -> _Neighbourhood:
    position = np.asarray(position, dtype=float)
    neighbours = np.asarray(neighbours, dtype=float).reshape(-1, 2)
    delta = neighbours - position
    return _Neighbourhood(
        layout=layout,
        profile=profile,
        bearings=np.arctan2(delta[:, 1], delta[:, 0]),
        distances=np.hypot(delta[:, 0], delta[:, 1]),
        far_alpha=np.asarray(far_alpha, dtype=float).reshape(-1),
        loads=np.asarray(loads, dtype=float).reshape(-1),
    )


def _orientation(hood: _Neighbourhood, yaw: float) -> Orientation:
    radio, alpha, capacity = hood.links(np.array([yaw]))
    worst, own = _worst_sector(radio, capacity, hood.loads)
    with np.errstate(divide="ignore", invalid="ignore"):
        share = np.where(capacity[0] > 0, own[0] * hood.loads / capacity[0], 0.0)
    share = np.where(np.isfinite(share), share, 0.0)
    return Orientation(float(yaw), float(worst[0]), radio[0], alpha[0], capacity[0], share)


def _breakpoints(hood: _Neighbourhood, period: float) -> np.ndarray:
    """Sorted yaws in ``[0, period]`` where a neighbour changes radio or crosses a boresight."""
    offsets = hood.layout.offsets_array
    angles = np.concatenate([sector_boundaries(offsets), offsets])
    points = np.mod(hood.bearings[:, None] - angles[None, :], period).ravel()
    return np.unique(np.concatenate([[0.0, period], points]))


def _interval_optimum(hood: _Neighbourhood, low: float, high: float) -> tuple[float, float]:
    """Best yaw and lambda on ``[low, high]``, between consecutive breakpoints."""
    middle = 0.5 * (low + high)
    if hood.profile.b > 0:
        return _sampled_optimum(hood, low, high)
    domain = _link_domain(hood, middle, low, high)
    if domain is None:
        return middle, 0.0
    lo, hi = domain

    def worst_load(y: float) -> float:
        value = hood.lam(np.array([y]))[0]
        return 1.0 / value if value > 0 else math.inf

    candidates = [lo, hi, 0.5 * (lo + hi)]
    if hi - lo > YAW_ATOL:
        result = minimize_scalar(
            worst_load, bounds=(lo, hi), method="bounded", options={"xatol": YAW_ATOL}
        )
        candidates.append(float(result.x))
    values = hood.lam(np.array(candidates))
    best = int(np.argmax(values))
    return candidates[best], float(values[best])


def _link_domain(
    hood: _Neighbourhood, middle: float, low: float, high: float
) -> tuple[float, float] | None:
    """Sub-interval of ``[low, high]`` where every link is above the threshold.

    With the radio and the sign of ``alpha`` fixed on the interval, ``u = |alpha|`` (degrees)
    is linear in the yaw and the capacity is ``K + b u^2 + s u`` with ``s = c D + e``; the
    threshold condition is a quadratic inequality in ``u``.
    """
    p = hood.profile
    _, alpha_mid, _ = hood.links(np.array([middle]))
    alpha_mid = alpha_mid[0]
    far = np.abs(hood.far_alpha) * _DEG
    dist = hood.distances
    constant = p.f + (p.d + p.a * dist) * dist + p.b * far * far + (p.c * dist + p.e) * far
    slope = p.c * dist + p.e
    lo, hi = low, high
    for k in range(len(dist)):
        u_range = _quadratic_superlevel(p.b, slope[k], constant[k] - p.threshold)
        if u_range is None:
            return None
        u_low, u_high = u_range
        sign = 1.0 if alpha_mid[k] >= 0 else -1.0
        # alpha(y) = alpha_mid - (y - middle); u = sign * alpha * DEG
        anchor = middle + alpha_mid[k]
        ends = (anchor - sign * u_low / _DEG, anchor - sign * u_high / _DEG)
        lo, hi = max(lo, min(ends)), min(hi, max(ends))
        if lo > hi:
            return None
    return lo, hi


def _quadratic_superlevel(b: float, s: float, k: float) -> tuple[float, float] | None:
    """``{u >= 0 : b u^2 + s u + k >= 0}`` for ``b <= 0``, as ``(low, high)``."""
    if b < 0:
        disc = s * s - 4.0 * b * k
        if disc < 0:
            return None
        root = math.sqrt(disc)
        u1, u2 = sorted(((-s + root) / (2 * b), (-s - root) / (2 * b)))
        low, high = max(u1, 0.0), u2
    elif s < 0:
        low, high = 0.0, -k / s
    elif s > 0:
        low, high = max(-k / s, 0.0), math.inf
    else:
        low, high = (0.0, math.inf) if k >= 0 else (1.0, 0.0)
    return (low, high) if low <= high else None


def _sampled_optimum(hood: _Neighbourhood, low: float, high: float) -> tuple[float, float]:
    grid = np.linspace(low, high, _FALLBACK_SAMPLES)
    values = hood.lam(grid)
    best = int(np.argmax(values))
    a, b = grid[max(best - 1, 0)], grid[min(best + 1, len(grid) - 1)]
    result = minimize_scalar(
        lambda y: -hood.lam(np.array([y]))[0],
        bounds=(a, b),
        method="bounded",
        options={"xatol": YAW_ATOL},
    )
    if -result.fun > values[best]:
        return float(result.x), float(-result.fun)
    return float(grid[best]), float(values[best])
