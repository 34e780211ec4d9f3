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
in closed form and the convex function minimized by golden-section search, on all intervals at
once; the global maximum is the best interval optimum. Profiles with ``b > 0`` fall back to
dense sampling and a local refinement.

References
----------
R. K. Sheshadri et al., "SkyHaul", section "SkyHaul Design", Solve_Orient.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from skyhaul_opt.capacity.profile import RadioProfile
from skyhaul_opt.geometry import sector_boundaries, serving_radio
from skyhaul_opt.instance.model import RadioLayout

_DEG = 180.0 / math.pi
YAW_ATOL = 1e-9
_FALLBACK_SAMPLES = 64
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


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
    low, high = points[:-1], points[1:]
    keep = high > low
    low, high = low[keep], high[keep]
    if profile.b > 0:
        candidates = _sampled_candidates(hood, low, high)
    else:
        candidates = _convex_candidates(hood, low, high)
    if candidates.size == 0:
        return _orientation(hood, 0.0)
    candidates = np.mod(candidates, period)
    values = hood.lam(candidates)
    best = values.max()
    if best <= 0:
        return _orientation(hood, 0.0)
    near = values >= best * (1 - 1e-12)
    return _orientation(hood, float(candidates[near].min()))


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


@dataclass(frozen=True)
class _Pieces:
    """The neighbourhood on intervals where radios and the signs of ``alpha`` are fixed.

    There ``u = |alpha|`` (degrees) is linear in the yaw, so capacities are quadratics in the
    yaw and sector sums a matrix product: much cheaper than re-deriving the radios.
    """

    middle: np.ndarray  # (I,)
    alpha_mid: np.ndarray  # (I, N)
    sign: np.ndarray  # (I, N)
    sectors: np.ndarray  # (I, N, M) one-hot sector membership
    constant: np.ndarray  # (N,) K_b: the capacity terms that do not depend on the yaw
    slope: np.ndarray  # (N,) s_b = c D + e
    hood: _Neighbourhood

    @classmethod
    def build(cls, hood: _Neighbourhood, low: np.ndarray, high: np.ndarray) -> _Pieces:
        p = hood.profile
        middle = 0.5 * (low + high)
        radio, alpha_mid, _ = hood.links(middle)
        count = len(hood.layout.offsets_array)
        sectors = (radio[:, :, None] == np.arange(count)[None, None, :]).astype(float)
        far = np.abs(hood.far_alpha) * _DEG
        dist = hood.distances
        constant = p.f + (p.d + p.a * dist) * dist + p.b * far * far + (p.c * dist + p.e) * far
        sign = np.where(alpha_mid >= 0, 1.0, -1.0)
        return cls(middle, alpha_mid, sign, sectors, constant, p.c * dist + p.e, hood)

    def worst_load(self, yaws: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """``max_m sum T_b / C_b`` at ``yaws[j]`` on interval ``rows[j]`` (inf: a link is lost)."""
        p = self.hood.profile
        u = self.sign[rows] * (self.alpha_mid[rows] - (yaws - self.middle[rows])[:, None]) * _DEG
        raw = self.constant + (p.b * u + self.slope) * u
        alive = raw >= p.threshold
        ratio = self.hood.loads / np.where(alive, np.minimum(raw, p.cap), 1.0)
        sums = np.einsum("jn,jnm->jm", np.where(alive, ratio, 0.0), self.sectors[rows])
        return np.where(alive.all(axis=1), sums.max(axis=1), np.inf)

    def upper_bound(self, low: np.ndarray, high: np.ndarray) -> np.ndarray:
        """An upper bound of ``min_m lambda_m`` on each interval, from the best capacities."""
        p = self.hood.profile
        u_ends = (
            np.abs(
                np.stack(
                    [
                        self.alpha_mid - (low - self.middle)[:, None],
                        self.alpha_mid - (high - self.middle)[:, None],
                    ]
                )
            )
            * _DEG
        )
        u_lo, u_hi = u_ends.min(axis=0), u_ends.max(axis=0)
        if p.b < 0:
            u_best = np.clip(-self.slope / (2 * p.b), u_lo, u_hi)
        else:
            u_best = np.where(self.slope > 0, u_hi, u_lo)
        best = p.clip(self.constant + (p.b * u_best + self.slope) * u_best)
        with np.errstate(divide="ignore"):
            ratio = np.where(best > 0, self.hood.loads / np.where(best > 0, best, 1.0), np.inf)
        sums = np.einsum("in,inm->im", np.where(np.isfinite(ratio), ratio, 0.0), self.sectors)
        worst = np.where(np.isfinite(ratio).all(axis=1), sums.max(axis=1), np.inf)
        with np.errstate(divide="ignore"):
            return 1.0 / worst


def _golden(pieces: _Pieces, rows: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Golden-section minimization of the worst load on each row's ``[a, b]`` at once."""
    while rows.size and np.max(b - a) > YAW_ATOL:
        c = b - _GOLDEN * (b - a)
        d = a + _GOLDEN * (b - a)
        values = pieces.worst_load(np.concatenate([c, d]), np.concatenate([rows, rows]))
        left_better = values[: len(c)] <= values[len(c) :]
        b = np.where(left_better, d, b)
        a = np.where(left_better, a, c)
    return 0.5 * (a + b)


def _convex_candidates(hood: _Neighbourhood, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Per interval: the ends of the link domain and the golden-section optimum inside it.

    On each interval ``max_m sum T_b / C_b`` is convex where every link exists, so the search
    converges to its global minimum. Intervals whose upper bound cannot beat the best value
    seen at the domain ends are skipped.
    """
    lo, hi = _link_domain(hood, low, high)
    feasible = lo <= hi
    if not feasible.any():
        return np.array([])
    rows = np.flatnonzero(feasible)
    pieces = _Pieces.build(hood, low[rows], high[rows])
    lo, hi = lo[rows], hi[rows]
    local = np.arange(len(rows))
    ends = np.concatenate([lo, hi, 0.5 * (lo + hi)])
    with np.errstate(divide="ignore"):
        seen = 1.0 / pieces.worst_load(ends, np.concatenate([local, local, local]))
    bound = pieces.upper_bound(lo, hi)
    search = local[bound > seen.max() * (1 + 1e-12)]
    optimum = _golden(pieces, search, lo[search], hi[search])
    return np.concatenate([ends, optimum])


def _link_domain(
    hood: _Neighbourhood, low: np.ndarray, high: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Sub-interval of each ``[low, high]`` where every link is above the threshold.

    With the radio and the sign of ``alpha`` fixed on an interval, ``u = |alpha|`` (degrees)
    is linear in the yaw and the capacity is ``K + b u^2 + s u`` with ``s = c D + e``; the
    threshold condition is a quadratic inequality in ``u``, solved once per neighbour.
    """
    p = hood.profile
    middle = 0.5 * (low + high)
    _, alpha_mid, _ = hood.links(middle)
    far = np.abs(hood.far_alpha) * _DEG
    dist = hood.distances
    constant = p.f + (p.d + p.a * dist) * dist + p.b * far * far + (p.c * dist + p.e) * far
    u_low, u_high = _quadratic_superlevel(p.b, p.c * dist + p.e, constant - p.threshold)
    sign = np.where(alpha_mid >= 0, 1.0, -1.0)
    # alpha(y) = alpha_mid - (y - middle), so y = middle + alpha_mid - sign * u / DEG
    anchor = middle[:, None] + alpha_mid
    with np.errstate(invalid="ignore"):
        end_a = anchor - sign * u_low[None, :] / _DEG
        end_b = anchor - sign * u_high[None, :] / _DEG
    lo = np.maximum(low, np.fmin(end_a, end_b).max(axis=1))
    hi = np.minimum(high, np.fmax(end_a, end_b).min(axis=1))
    empty = np.isnan(u_low).any()
    if empty:
        return lo, lo - 1.0
    return lo, hi


def _quadratic_superlevel(b: float, s: np.ndarray, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``{u >= 0 : b u^2 + s u + k >= 0}`` for ``b <= 0`` as ``(low, high)``; nan if empty."""
    s = np.asarray(s, dtype=float)
    k = np.asarray(k, dtype=float)
    if b < 0:
        disc = s * s - 4.0 * b * k
        with np.errstate(invalid="ignore"):
            root = np.sqrt(disc)
        u1 = (-s + root) / (2 * b)
        u2 = (-s - root) / (2 * b)
        low, high = np.maximum(np.fmin(u1, u2), 0.0), np.fmax(u1, u2)
    else:
        with np.errstate(divide="ignore", invalid="ignore"):
            crossing = -k / s
        low = np.where(s > 0, np.maximum(crossing, 0.0), 0.0)
        high = np.where(s < 0, crossing, np.inf)
        flat_bad = (s == 0) & (k < 0)
        low = np.where(flat_bad, np.nan, low)
    empty = ~(low <= high)
    return np.where(empty, np.nan, low), np.where(empty, np.nan, high)


def _sampled_candidates(hood: _Neighbourhood, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Fallback for non-concave profiles (``b > 0``): dense samples, refined around the best."""
    steps = np.linspace(0.0, 1.0, _FALLBACK_SAMPLES)
    grid = low[:, None] + (high - low)[:, None] * steps[None, :]
    values = hood.lam(grid.ravel()).reshape(grid.shape)
    best = np.argmax(values, axis=1)
    rows = np.arange(len(low))
    a = grid[rows, np.maximum(best - 1, 0)]
    b = grid[rows, np.minimum(best + 1, _FALLBACK_SAMPLES - 1)]
    while np.max(b - a, initial=0.0) > YAW_ATOL:
        c = b - _GOLDEN * (b - a)
        d = a + _GOLDEN * (b - a)
        values_cd = hood.lam(np.concatenate([c, d]))
        left_better = values_cd[: len(c)] >= values_cd[len(c) :]
        b = np.where(left_better, d, b)
        a = np.where(left_better, a, c)
    return np.concatenate([grid[rows, best], 0.5 * (a + b)])
