"""Lower bounds on the relays the sector planner deploys in one GS sector.

Whatever chains :class:`~skyhaul_opt.heuristics.sector_planner.SectorPlanner` returns for the
sessions ``k`` of a sector, each chain's hop count ``n_k`` keeps every later hop within reach
(``interior_ok``) and the first hops share the GS radio: ``sum_k s_k(n_k) <= 1``, with
``s_k(n)`` the radio time of chain ``k``'s first hop. The fewest relays under these two
constraints, ``min sum_k (n_k - 1)``, is a multiple-choice knapsack; its Lagrangian dual

    L(mu) = sum_k min_n [(n - 1) + mu s_k(n)] - mu,   mu >= 0,

is a lower bound for every ``mu`` (weak duality), maximized here by a golden-section search on
``log mu`` (``L`` is concave in ``mu``). The radial step only adds hops to the planner's chains,
so the bound holds for the verified configuration at that GS yaw too.

The bound is computed either at one boresight, with the planner's bend side per chain (tight),
or for a whole interval of boresights and both sides (each share at its smallest over the
interval), which bounds every yaw at which the sector keeps the same sessions. Shares are
taken a relative ``1e-9`` below their value so that rounding never lifts the bound above the
planner's count.
"""

from __future__ import annotations

import math

import numpy as np

from skyhaul_opt.heuristics.zigzag import first_hops, half_turn
from skyhaul_opt.instance.model import Application, Instance
from skyhaul_opt.margins import planned_capacity, safe_range

_DEG = 180.0 / math.pi
_SLACK = 1e-9
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
_LOG_MU = (-14.0, 21.0)  # mu from 1e-6 to 1e9: relays per unit of radio time
_STEPS = 32


def _hop_counts(apps: list[Application], shortest: float, delta: float) -> np.ndarray:
    """Hop counts ``1..n_max`` the planner can return, as a ``(n_max,)`` array.

    The planner rounds its relaxation up (hops of at least ``shortest``, weight
    ``r / cos(delta)``) and repairs up to ``ceil(r / shortest)`` hops: no chain gets more
    than the larger of the two, plus one for rounding.
    """
    longest = max(a.radius for a in apps)
    top = max(math.ceil(longest / shortest), math.ceil(longest / (math.cos(delta) * shortest)))
    return np.arange(1, min(top, 10**6) + 2)


def _off_boresight_deg(bearing: np.ndarray, low: float, high: float) -> np.ndarray:
    """Smallest ``|bearing - b|`` over boresights ``b`` in ``[low, high]`` (degrees)."""
    width = high - low
    ahead = np.mod(bearing - low, 2 * math.pi)
    inside = ahead <= width
    gap = np.minimum(ahead - width, 2 * math.pi - ahead)
    return np.where(inside, 0.0, gap) * _DEG


def _best_raw(instance: Instance, length: np.ndarray, u_low: np.ndarray) -> np.ndarray:
    """Largest raw capacity of a first hop of ``length`` with GS angle at least ``u_low``."""
    p = instance.profile
    slope = p.c * length + p.e
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = -slope / (2 * p.b) if p.b != 0 else np.full_like(length, np.inf)
    options = [u_low, np.clip(vertex, u_low, 180.0), np.full_like(u_low, 180.0)]
    return np.max([p.raw(length, u, 0.0) for u in options], axis=0)


def share_table(
    instance: Instance,
    apps: list[Application],
    target: float,
    boresight: tuple[float, float],
    sides: list[int] | None = None,
) -> tuple[np.ndarray, np.ndarray] | None:
    """Lower bounds on ``s_k(n)`` for every chain and hop count, and the hop counts.

    Parameters
    ----------
    instance
        The instance.
    apps
        The sector's applications.
    target
        The satisfaction every session must reach.
    boresight
        ``(low, high)``: the GS radio's boresight lies in this interval (radians).
    sides
        The planner's bend side per chain; ``None`` takes the smaller share of both sides.

    Returns
    -------
    tuple or None
        ``(shares, hops)``, shares of shape ``(K, N)`` (inf where a hop count is not allowed);
        ``None`` when a session has no safe range at all (the planner gives up).
    """
    profile = instance.profile
    delta = half_turn(instance.relay_radios)
    loads = np.array([target * instance.app_load(a.id) for a in apps])
    reach = np.asarray(safe_range(profile, loads), dtype=float).reshape(-1)
    if not np.isfinite(reach).all():
        return None
    shortest = max(instance.flight.safety_distance, 1.0)
    hops = _hop_counts(apps, shortest, delta)
    radius = np.array([a.radius for a in apps])
    theta = np.array([a.theta for a in apps])
    length, offset = first_hops(radius, hops, delta)
    interior = (hops[None, :] == 1) | (length <= reach[:, None] * (1 + 1e-9))
    choices = [np.ones(len(apps))] if delta == 0 else [np.ones(len(apps)), -np.ones(len(apps))]
    if sides is not None:
        choices = [np.asarray(sides, dtype=float)]
    best = np.full(length.shape, -np.inf)
    for side in choices:
        bearing = theta[:, None] + side[:, None] * offset
        u_low = _off_boresight_deg(bearing, *boresight)
        best = np.maximum(best, _best_raw(instance, length, u_low))
    capacity = planned_capacity(profile, best)
    with np.errstate(divide="ignore"):
        shares = np.where(
            capacity > 0, loads[:, None] / np.where(capacity > 0, capacity, 1.0), np.inf
        )
    return np.where(interior, shares * (1 - _SLACK), np.inf), hops


def knapsack_bound(shares: np.ndarray, hops: np.ndarray) -> float:
    """``max_mu L(mu)`` rounded up: the fewest relays with ``sum_k s_k(n_k) <= 1``.

    Returns ``inf`` when even the smallest shares exceed the radio.
    """
    if shares.shape[0] == 0:
        return 0.0
    smallest = shares.min(axis=1)
    if not np.isfinite(smallest).all() or smallest.sum() > 1.0:
        return math.inf
    cost = (hops - 1).astype(float)[None, :]
    finite = np.isfinite(shares)
    weight = np.where(finite, shares, 0.0)

    def dual(t: float) -> float:
        mu = math.exp(t)
        values = np.where(finite, cost + mu * weight, np.inf)
        return float(values.min(axis=1).sum()) - mu

    lo, hi = _LOG_MU
    best = float(np.where(finite, cost, np.inf).min(axis=1).sum())  # mu = 0
    c, d = hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo)
    fc, fd = dual(c), dual(d)
    for _ in range(_STEPS):
        if fc >= fd:
            hi, d, fd = d, c, fc
            c = hi - _GOLDEN * (hi - lo)
            fc = dual(c)
        else:
            lo, c, fc = c, d, fd
            d = lo + _GOLDEN * (hi - lo)
            fd = dual(d)
    best = max(best, fc, fd)
    return float(math.ceil(best - 1e-6))


def sector_relay_bound(
    instance: Instance,
    apps: list[Application],
    target: float,
    boresight: tuple[float, float],
    sides: list[int] | None = None,
) -> float:
    """A lower bound on the relays the sector planner deploys for ``apps``.

    Parameters
    ----------
    instance
        The instance.
    apps
        The sector's applications.
    target
        The satisfaction every session must reach.
    boresight
        ``(low, high)``: the interval the GS radio's boresight lies in (radians); a single
        boresight is ``(b, b)``.
    sides
        The planner's bend side per chain at a single boresight; ``None`` for both.

    Returns
    -------
    float
        A whole number of relays, or ``inf`` when the sector cannot be served.
    """
    if not apps:
        return 0.0
    table = share_table(instance, apps, target, boresight, sides)
    if table is None:
        return math.inf
    return knapsack_bound(*table)
