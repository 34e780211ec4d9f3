"""Relay chains whose hops are sized to the radios at their ends (beyond the paper's model).

The paper's Init_Deploy prices a chain by one hop length: every hop of a chain is as short as
its most loaded radio needs. Here the first hop leaves a radio that other links share (the GS
radio of a sector, or a shared relay's radio) and may have to be short, while every later hop
runs between radios that carry only this chain's traffic and may be as long as
``safe_range(demand)`` allows. For one chain this is one-dimensional:

    minimize ``n`` (hops), then ``L_1`` (the first hop's length)
    subject to ``L_1 <= first_max``, ``L_k <= other_max`` for ``k >= 2``, every
    ``L_k >= shortest``, and the chain reaching its end.

With relays whose two chain radios are ``pi - 2 delta`` apart, segments alternate between
``theta' + delta`` and ``theta' - delta`` (:mod:`..zigzag`); with ``A`` the summed length of the
odd hops (1st, 3rd, ...) and ``B`` of the even ones, the chain ends at distance

    ``reach = sqrt((A + B)^2 cos^2(delta) + (A - B)^2 sin^2(delta))``

from its start, in the direction ``theta' + atan((A - B) tan(delta) / (A + B))``: rotating the
whole chain (``theta'``) puts its end on any point at that distance. For ``delta <= 45`` deg
(every radio layout whose widest pair is at least 90 deg apart: back-to-back radios, three at
120 deg, four at 90 deg) ``reach`` increases with every hop length, so

- ``n`` hops reach distance ``D`` iff they do with every hop at its longest; the fewest hops are
  the smallest such ``n`` (one hop: ``D <= first_max``);
- for that ``n``, the shortest first hop is the root of ``reach(L_1) = D`` with the other hops at
  their longest: a quadratic in ``L_1``, solved in closed form. Where that root is below
  ``shortest`` the first hop is ``shortest`` and the later hops shrink by a common factor,
  found by bisection on the (increasing) reach.

This is exact (the tests compare it with brute force on fine grids of hop positions). For
``delta > 45`` deg ``reach`` is not monotone in the even hops; the builder then uses the same
rule, which is valid but not proven minimal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Relative slack in the reach test, so that a chain planned exactly at its longest hops counts.
REACH_TOL = 1e-12
MAX_HOPS = 10_000
_BISECTION_STEPS = 100


@dataclass(frozen=True)
class SizedChain:
    """Hop lengths of one chain, from its start (the shared radio) to its end."""

    lengths: tuple[float, ...]

    @property
    def hops(self) -> int:
        """Number of links."""
        return len(self.lengths)

    @property
    def relays(self) -> int:
        """Relays between the two ends."""
        return len(self.lengths) - 1


def reach(lengths: np.ndarray | tuple[float, ...], delta: float) -> float:
    """Distance from a zig-zag chain's start to its end, for hop lengths ``lengths``."""
    lengths = np.asarray(lengths, dtype=float)
    if len(lengths) == 1:
        return float(lengths[0])
    odd = float(lengths[0::2].sum())
    even = float(lengths[1::2].sum())
    return math.hypot((odd + even) * math.cos(delta), (odd - even) * math.sin(delta))


def _others(hops: int, first: float, other: float) -> np.ndarray:
    lengths = np.full(hops, other, dtype=float)
    lengths[0] = first
    return lengths


def _shortest_first(hops: int, distance: float, other: float, delta: float) -> float:
    """The ``L_1`` with ``reach = distance`` when the other ``hops - 1`` hops are ``other``.

    ``reach^2 = (x + a + b)^2 c^2 + (x + a - b)^2 s^2`` with ``a`` the other odd hops' sum and
    ``b`` the even hops' sum: ``x^2 + 2 p x + q = 0`` with ``c^2 + s^2 = 1``.
    """
    a = other * ((hops + 1) // 2 - 1)
    b = other * (hops // 2)
    c2, s2 = math.cos(delta) ** 2, math.sin(delta) ** 2
    p = (a + b) * c2 + (a - b) * s2
    q = (a + b) ** 2 * c2 + (a - b) ** 2 * s2 - distance * distance
    return -p + math.sqrt(max(p * p - q, 0.0))


def fewest_hops(
    distance: float,
    first_max: float,
    other_max: float,
    delta: float,
    shortest: float = 0.0,
) -> SizedChain | None:
    """The fewest hops over ``distance``, then the shortest first hop (see the module).

    Parameters
    ----------
    distance
        From the chain's start to its end (m).
    first_max
        Longest first hop (what the shared radio at the start allows), m.
    other_max
        Longest later hop (what the chain's own radios allow), m.
    delta
        Half-turn of the zig-zag (0 for straight chains), radians.
    shortest
        Shortest hop (e.g. the safety distance), m.

    Returns
    -------
    SizedChain or None
        ``None`` when no chain fits: a first-hop limit below ``shortest``, later hops too
        short to advance, or a distance that even the fewest hops of at least ``shortest``
        overshoot.
    """
    if not (first_max >= shortest and first_max > 0 and distance >= 0):
        return None
    if distance <= first_max * (1 + REACH_TOL):
        return SizedChain((min(distance, first_max),)) if distance >= shortest else None
    if not other_max >= max(shortest, 1e-9) or math.cos(delta) <= 0:
        return None
    # reach with every hop at its longest grows by about other_max cos(delta) per hop
    estimate = math.ceil(distance / (other_max * math.cos(delta))) + 2
    for hops in range(2, min(estimate, MAX_HOPS) + 1):
        if reach(_others(hops, first_max, other_max), delta) >= distance * (1 - REACH_TOL):
            lengths = _sized(hops, distance, first_max, other_max, delta, shortest)
            return None if lengths is None else SizedChain(tuple(lengths))
    return None


def _sized(
    hops: int, distance: float, first_max: float, other_max: float, delta: float, shortest: float
) -> np.ndarray | None:
    """The lengths of ``hops`` hops (``None`` if even the shortest hops overshoot)."""
    if reach(np.full(hops, shortest), delta) > distance * (1 + REACH_TOL):
        return None  # more hops only reach farther: no chain fits
    first = min(max(_shortest_first(hops, distance, other_max, delta), shortest), first_max)
    lengths = _others(hops, first, other_max)
    if reach(lengths, delta) <= distance * (1 + REACH_TOL):
        return lengths
    # even the shortest first hop overshoots: shrink the later hops by a common factor
    low, high = shortest / other_max, 1.0
    for _ in range(_BISECTION_STEPS):
        middle = 0.5 * (low + high)
        if reach(_others(hops, first, other_max * middle), delta) > distance:
            high = middle
        else:
            low = middle
    return _others(hops, first, other_max * high)


def sized_chain_points(
    start: np.ndarray, end: np.ndarray, chain: SizedChain, delta: float, side: int = 1
) -> np.ndarray:
    """Positions of a sized chain's relays, from ``start`` towards ``end``.

    Hop ``k`` (from 1) runs along ``theta' + side delta`` for odd ``k`` and ``theta' - side
    delta`` for even ``k``, with ``theta'`` rotated so that the chain ends on ``end`` (up to
    the rounding of its lengths).

    Returns
    -------
    numpy.ndarray
        Shape ``(chain.relays, 2)``.
    """
    start = np.asarray(start, dtype=float)
    end = np.asarray(end, dtype=float)
    lengths = np.asarray(chain.lengths, dtype=float)
    if chain.hops <= 1:
        return np.zeros((0, 2))
    gap = end - start
    theta = math.atan2(gap[1], gap[0])
    odd, even = float(lengths[0::2].sum()), float(lengths[1::2].sum())
    twist = math.atan2((odd - even) * math.sin(delta), (odd + even) * math.cos(delta))
    base = theta - side * twist
    scale = float(np.hypot(*gap)) / reach(lengths, delta)  # 1 up to rounding
    points, position = [], start.copy()
    for k, length in enumerate(lengths[:-1]):
        direction = base + side * delta * (1 if k % 2 == 0 else -1)
        position = position + scale * length * np.array([math.cos(direction), math.sin(direction)])
        points.append(position.copy())
    return np.array(points)
