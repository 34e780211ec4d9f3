"""Relay chains whose links sit on radio boresights: straight for even layouts, zig-zag otherwise.

A relay's in- and out-links are both on boresight when the angle between them, seen from
the relay, equals the separation of two of its radios. With two radios back to back (or any
layout with opposite boresights) that is a straight line. With three radios 120 deg apart a
straight chain is 30 deg off at both ends of every link, which costs most of the capacity
beyond ~100 m (DESIGN §2); instead the chain **zig-zags**: every relay turns the path by
``2 delta``, where ``delta = (pi - s) / 2`` and ``s`` is the radio separation closest to ``pi``
(60 deg turns for three radios).

With ``n`` hops of length ``L`` alternating between directions ``theta + delta`` and
``theta - delta``, an even ``n`` ends on the ray exactly, at ``n L cos(delta)``; an odd ``n``
ends ``L sin(delta)`` off it, so the whole chain is rotated by ``atan(tan(delta) / n)`` to end
on the application. Either way ``L = r / sqrt(n^2 cos^2(delta) + [n odd] sin^2(delta))``.
"""

from __future__ import annotations

import math

import numpy as np

from skyhaul_opt.geometry import wrap_angle
from skyhaul_opt.instance.model import RadioLayout


def best_separation(layout: RadioLayout) -> tuple[float, int, int]:
    """The separation of two radios closest to ``pi``, and the two radios.

    Returns
    -------
    tuple
        ``(separation, radio_a, radio_b)``; separation in ``[0, pi]``.

    Raises
    ------
    ValueError
        For a single radio (a relay needs two links on different radios).
    """
    offsets = layout.offsets_array
    if len(offsets) < 2:
        raise ValueError("a relay chain needs relays with at least two radios")
    best = (-1.0, 0, 1)
    for a in range(len(offsets)):
        for b in range(a + 1, len(offsets)):
            separation = abs(float(wrap_angle(offsets[b] - offsets[a])))
            if separation > best[0] + 1e-12:
                best = (separation, a, b)
    return best


def half_turn(layout: RadioLayout) -> float:
    """``delta``: how far each chain segment deviates from the straight line (radians)."""
    separation, _, _ = best_separation(layout)
    return 0.5 * (math.pi - separation)


def hop_length(distance: float, hops: int, delta: float) -> float:
    """Segment length of an ``hops``-hop chain spanning ``distance``."""
    odd = hops % 2
    return distance / math.sqrt(hops * hops * math.cos(delta) ** 2 + odd * math.sin(delta) ** 2)


def hops_for_length(distance: float, longest: float, delta: float) -> int:
    """The fewest hops whose segments are at most ``longest``."""
    if longest <= 0:
        raise ValueError("the longest hop must be positive")
    hops = max(1, math.ceil(distance / (longest * math.cos(delta)) - 1e-9) - 1)
    while hop_length(distance, hops, delta) > longest * (1 + 1e-12):
        hops += 1
    return hops


def chain_points(
    start: np.ndarray, end: np.ndarray, hops: int, delta: float, side: int = 1
) -> np.ndarray:
    """Positions of the ``hops - 1`` relays of a chain from ``start`` to ``end``.

    Parameters
    ----------
    start, end
        The chain's ends (e.g. the GS and an application).
    hops
        Number of links.
    delta
        Half-turn (0 for a straight chain).
    side
        +1 or -1: whether the first segment deviates counter-clockwise or clockwise.

    Returns
    -------
    numpy.ndarray
        Shape ``(hops - 1, 2)``, from ``start`` towards ``end``.
    """
    start = np.asarray(start, dtype=float)
    end = np.asarray(end, dtype=float)
    delta_vec = end - start
    distance = float(np.hypot(*delta_vec))
    theta = math.atan2(delta_vec[1], delta_vec[0])
    if hops <= 1:
        return np.zeros((0, 2))
    length = hop_length(distance, hops, delta)
    twist = math.atan(math.tan(delta) / hops) if hops % 2 else 0.0
    base = theta - side * twist
    points, position = [], start.copy()
    for k in range(hops - 1):
        direction = base + side * delta * (1 if k % 2 == 0 else -1)
        position = position + length * np.array([math.cos(direction), math.sin(direction)])
        points.append(position.copy())
    return np.array(points)


def first_hop_bearing(theta: float, hops: int, delta: float, side: int) -> float:
    """Bearing from the chain's start to its first relay (or to the end for one hop)."""
    if hops <= 1:
        return theta
    twist = math.atan(math.tan(delta) / hops) if hops % 2 else 0.0
    return theta + side * (delta - twist)


def first_hops(radius: np.ndarray, hops: np.ndarray, delta: float) -> tuple[np.ndarray, np.ndarray]:
    """First-hop length and bearing offset ``delta - twist`` for every (chain, hop count).

    The vectorized :func:`hop_length` and :func:`first_hop_bearing` (without the side):
    arrays of shape ``(len(radius), len(hops))``; one hop is the straight link (offset 0).
    """
    n = hops.astype(float)[None, :]
    odd = (hops % 2).astype(float)[None, :]
    length = radius[:, None] / np.sqrt(n * n * math.cos(delta) ** 2 + odd * math.sin(delta) ** 2)
    twist = np.where(odd > 0, np.arctan(math.tan(delta) / n), 0.0)
    offset = np.broadcast_to(delta - twist, length.shape)
    single = hops[None, :] == 1
    return np.where(single, radius[:, None], length), np.where(single, 0.0, offset)


def chain_yaw(layout: RadioLayout, bearing_in: float, bearing_out: float) -> float:
    """Yaw of a relay with two neighbours that minimizes the larger off-boresight angle.

    For every pair of radios ``(a, b)`` the yaw ``psi`` that balances
    ``bearing_in - psi - o_a`` and ``bearing_out - psi - o_b`` leaves both at half their
    mismatch; the pair with the smallest mismatch wins.
    """
    offsets = layout.offsets_array
    best_yaw, best_gap = 0.0, math.inf
    for a in range(len(offsets)):
        for b in range(len(offsets)):
            if a == b:
                continue
            first = bearing_in - offsets[a]
            second = bearing_out - offsets[b]
            gap = abs(float(wrap_angle(second - first)))
            if gap < best_gap - 1e-12:
                best_gap = gap
                best_yaw = first + 0.5 * float(wrap_angle(second - first))
    return best_yaw % layout.period


def chain_yaw_between(
    layout: RadioLayout, before: np.ndarray, here: np.ndarray, after: np.ndarray
) -> float:
    """:func:`chain_yaw` of a relay at ``here`` between neighbours at ``before`` and ``after``."""
    return chain_yaw(
        layout,
        math.atan2(before[1] - here[1], before[0] - here[0]),
        math.atan2(after[1] - here[1], after[0] - here[0]),
    )
