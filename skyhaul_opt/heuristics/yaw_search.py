"""Exact search for the best yaw of one UAV (the continuous maximization of Solve_Orient).

Sector memberships change only where a neighbour crosses a sector boundary, and ``|alpha|``
has a kink where a neighbour crosses a boresight; these breakpoints cut ``[0, period)`` into
intervals. On each, with ``b <= 0``, every capacity is a concave quadratic in the yaw, so the
worst load ``max_m sum_b T_b / C_b`` is convex where every link exists: that sub-interval is
found in closed form and the convex function minimized by golden-section search, on all
intervals at once, skipping intervals whose upper bound cannot beat the best value seen.
Profiles with ``b > 0`` fall back to dense sampling with a local refinement.

The exact maximum often sits *at* a breakpoint where a neighbour crosses a sector boundary,
or at a yaw where a link just reaches the threshold: edges where the verdict flips under any
perturbation. The search therefore runs on each interval shrunk by
:data:`~skyhaul_opt.margins.SECTOR_MARGIN_RAD` at its sector-boundary ends, and on link domains
where every link keeps :data:`~skyhaul_opt.margins.CAPACITY_MARGIN_MBPS` above the threshold.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from skyhaul_opt.geometry import sector_boundaries
from skyhaul_opt.heuristics.neighbourhood import Neighbourhood
from skyhaul_opt.margins import CAPACITY_MARGIN_MBPS, SECTOR_MARGIN_RAD

_DEG = 180.0 / math.pi
YAW_ATOL = 1e-9
_FALLBACK_SAMPLES = 64
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def candidate_yaws(hood: Neighbourhood, period: float) -> np.ndarray:
    """Yaws among which the best lies: interval optima and link-domain ends (unsorted).

    Every candidate keeps the sector margin from every sector-boundary crossing: intervals
    are shrunk by it at such ends (and dropped when nothing is left).
    """
    points = breakpoints(hood, period)
    crossings = sector_crossings(hood, period)
    low, high = points[:-1], points[1:]
    low = low + SECTOR_MARGIN_RAD * _near(low, crossings, period)
    high = high - SECTOR_MARGIN_RAD * _near(high, crossings, period)
    keep = high > low
    low, high = low[keep], high[keep]
    if hood.profile.b > 0:
        return _sampled_candidates(hood, low, high)
    return _convex_candidates(hood, low, high)


def breakpoints(hood: Neighbourhood, period: float) -> np.ndarray:
    """Sorted yaws in ``[0, period]`` where a neighbour changes radio or crosses a boresight."""
    offsets = hood.layout.offsets_array
    angles = np.concatenate([sector_boundaries(offsets), offsets])
    points = np.mod(hood.bearings[:, None] - angles[None, :], period).ravel()
    return np.unique(np.concatenate([[0.0, period], points]))


def sector_crossings(hood: Neighbourhood, period: float) -> np.ndarray:
    """Yaws in ``[0, period)`` where a neighbour sits exactly on a sector boundary."""
    boundaries = sector_boundaries(hood.layout.offsets_array)
    return np.mod(hood.bearings[:, None] - boundaries[None, :], period).ravel()


def _near(yaws: np.ndarray, crossings: np.ndarray, period: float) -> np.ndarray:
    """Whether each yaw is (to rounding) one of the crossings, circularly modulo ``period``."""
    if not len(crossings) or not len(yaws):
        return np.zeros(len(yaws), dtype=bool)
    gap = np.abs(np.remainder(yaws[:, None] - crossings[None, :] + period / 2, period) - period / 2)
    return (gap <= 1e-12).any(axis=1)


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
    hood: Neighbourhood

    @classmethod
    def build(cls, hood: Neighbourhood, low: np.ndarray, high: np.ndarray) -> _Pieces:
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
        return self.rows(rows).worst_load(yaws)

    def rows(self, rows: np.ndarray) -> _Rows:
        """The pieces of the given intervals, gathered once for repeated evaluation."""
        return _Rows(
            self.sign[rows], self.alpha_mid[rows], self.middle[rows], self.sectors[rows], self
        )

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


@dataclass(frozen=True)
class _Rows:
    """Some intervals' pieces, gathered: the golden-section loop evaluates them many times."""

    sign: np.ndarray  # (J, N)
    alpha_mid: np.ndarray  # (J, N)
    middle: np.ndarray  # (J,)
    sectors: np.ndarray  # (J, N, M)
    pieces: _Pieces

    def worst_load(self, yaws: np.ndarray) -> np.ndarray:
        """``max_m sum T_b / C_b`` at ``yaws[j]`` on row ``j`` (inf: a link is lost)."""
        pieces = self.pieces
        p = pieces.hood.profile
        u = self.sign * (self.alpha_mid - (yaws - self.middle)[:, None]) * _DEG
        raw = pieces.constant + (p.b * u + pieces.slope) * u
        alive = raw >= p.threshold
        ratio = pieces.hood.loads / np.where(alive, np.minimum(raw, p.cap), 1.0)
        sums = np.einsum("jn,jnm->jm", np.where(alive, ratio, 0.0), self.sectors)
        return np.where(alive.all(axis=1), sums.max(axis=1), np.inf)


def _golden(pieces: _Pieces, rows: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Golden-section minimization of the worst load on each row's ``[a, b]`` at once."""
    both = pieces.rows(np.concatenate([rows, rows]))  # every step evaluates c and d of each row
    while rows.size:
        width = b - a
        if not np.max(width) > YAW_ATOL:  # (a nan width stops too)
            break
        c = b - _GOLDEN * width
        d = a + _GOLDEN * width
        values = both.worst_load(np.concatenate([c, d]))
        left_better = values[: len(c)] <= values[len(c) :]
        b = np.where(left_better, d, b)
        a = np.where(left_better, a, c)
    return 0.5 * (a + b)


def _convex_candidates(hood: Neighbourhood, low: np.ndarray, high: np.ndarray) -> np.ndarray:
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
    hood: Neighbourhood, low: np.ndarray, high: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Sub-interval of each ``[low, high]`` where every link keeps the margin above the threshold.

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
    floor = p.threshold + CAPACITY_MARGIN_MBPS  # domain ends keep the margin, not the edge
    u_low, u_high = _quadratic_superlevel(p.b, p.c * dist + p.e, constant - floor)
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


def _sampled_candidates(hood: Neighbourhood, low: np.ndarray, high: np.ndarray) -> np.ndarray:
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
