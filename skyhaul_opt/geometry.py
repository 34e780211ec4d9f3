"""Planar geometry of directional radios: bearings, serving radios and off-boresight angles.

Conventions (DESIGN §1): positions in metres, ``x`` east and ``y`` north of the ground-station
UAV; angles in radians inside the code, mathematical (counter-clockwise from east). A UAV with
yaw ``psi`` and radio mounting offsets ``o_m`` points radio ``m`` at ``psi + o_m``.

**The serving-radio rule** (one rule, used by the verifier and every solver through
:func:`serving_radio`):

1. ``bearing``, ``yaw`` and every offset are each reduced modulo ``2 pi`` first, then the
   difference ``bearing - yaw - offset_m`` is wrapped into ``[-pi, pi)``. Reducing the
   operands separately keeps the result exact to a few ulps of ``2 pi`` whatever the size of
   the yaw, so yaw 780 deg and yaw 60 deg give the same radio for every neighbour.
2. The neighbour is served by the radio with the smallest ``|difference|``; differences
   within :data:`SECTOR_TIE_TOL_RAD` of the smallest are **ties**, and a tie goes to the
   **lowest radio index**. The signed difference of the chosen radio is the off-boresight
   angle ``alpha``.

A neighbour exactly on a sector boundary (e.g. +-60 deg off a boresight of three radios) is
therefore served by the lower-numbered of the two radios, and stays so under rounding and
under any yaw change smaller than the tolerance. Solvers keep their configurations well away
from these boundaries (:mod:`skyhaul_opt.margins`); the verifier judges with this exact rule.

Every function is vectorized with numpy broadcasting.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

TWO_PI = 2.0 * math.pi

#: Two candidate radios whose ``|bearing - boresight|`` differ by at most this (radians) are
#: tied, and the lower radio index serves. 1e-9 rad (5.7e-8 deg) is far above the rounding of
#: the reduction (a few ulps of 2 pi, ~1e-15 rad; bearings from ``atan2`` of coordinates of up
#: to 1e5 m carry errors ~1e-15 rad) and of a degree/radian file round trip (1 ulp), so that
#: rounding never decides a tie, and far below the 1e-6 deg (1.7e-8 rad) perturbations that
#: solutions must withstand and the solvers' sector margin (1e-3 deg), so that it never turns
#: a clear choice into a tie.
SECTOR_TIE_TOL_RAD = 1e-9


def wrap_angle(angle: ArrayLike) -> NDArray[np.float64]:
    """Wrap angles into ``[-pi, pi)``.

    Parameters
    ----------
    angle
        Angles in radians, any shape.

    Returns
    -------
    numpy.ndarray
        The same angles, wrapped.
    """
    return np.mod(np.asarray(angle, dtype=float) + math.pi, TWO_PI) - math.pi


def bearing(origin: ArrayLike, target: ArrayLike) -> NDArray[np.float64]:
    """Bearing from ``origin`` to ``target``.

    Parameters
    ----------
    origin, target
        Points as arrays whose last axis is ``(x, y)``; they broadcast against each other.

    Returns
    -------
    numpy.ndarray
        Bearings in radians in ``(-pi, pi]``, counter-clockwise from east.
    """
    delta = np.asarray(target, dtype=float) - np.asarray(origin, dtype=float)
    return np.arctan2(delta[..., 1], delta[..., 0])


def distance(origin: ArrayLike, target: ArrayLike) -> NDArray[np.float64]:
    """Euclidean distance between points whose last axis is ``(x, y)``."""
    delta = np.asarray(target, dtype=float) - np.asarray(origin, dtype=float)
    return np.hypot(delta[..., 0], delta[..., 1])


def reduce_angle(angle: ArrayLike) -> NDArray[np.float64]:
    """Reduce angles modulo ``2 pi`` into ``[0, 2 pi)``.

    ``numpy.mod`` of a float by ``2 pi`` is correctly rounded (one rounding of the exact
    remainder by the float ``2 pi``), so the result is within an ulp of ``2 pi`` of the exact
    reduction for any finite input. A result that rounds up to ``2 pi`` is folded back to 0.
    """
    reduced = np.mod(np.asarray(angle, dtype=float), TWO_PI)
    return np.where(reduced >= TWO_PI, 0.0, reduced)


def serving_radio(
    bearings: ArrayLike, yaw: ArrayLike, offsets: ArrayLike
) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """Radio that serves each bearing, and the signed off-boresight angle.

    The rule is the module's: operands reduced modulo ``2 pi``, the smallest
    ``|bearing - yaw - offset|`` wins, differences within :data:`SECTOR_TIE_TOL_RAD` of the
    smallest are ties, and ties go to the lowest radio index.

    Parameters
    ----------
    bearings
        Bearings from the UAV to its neighbours (radians), any shape.
    yaw
        The UAV's yaw (radians); broadcasts against ``bearings``.
    offsets
        Mounting offsets of the UAV's ``M`` radios (radians), shape ``(M,)``.

    Returns
    -------
    radio : numpy.ndarray of int
        Index of the serving radio, the broadcast shape of ``bearings`` and ``yaw``.
    alpha : numpy.ndarray of float
        Signed off-boresight angle ``bearing - (yaw + offset[radio])`` wrapped to ``[-pi, pi)``.
    """
    offsets = reduce_angle(offsets)
    relative = reduce_angle(bearings) - reduce_angle(yaw)
    diffs = wrap_angle(relative[..., None] - offsets)
    size = np.abs(diffs)
    nearest = size.min(axis=-1, keepdims=True) if size.shape[-1] else size
    # argmax returns the first True: the lowest radio among the tied ones
    radio = np.argmax(size <= nearest + SECTOR_TIE_TOL_RAD, axis=-1)
    # the serving radio's entry of each row (take_along_axis, without its index building)
    rows = diffs.reshape(-1, diffs.shape[-1])
    alpha = rows[np.arange(rows.shape[0]), radio.reshape(-1)].reshape(radio.shape)
    return radio, alpha


def sector_clearance(
    bearings: ArrayLike, yaw: ArrayLike, offsets: ArrayLike
) -> NDArray[np.float64]:
    """Angular distance (radians) of each bearing from the nearest sector boundary.

    With the two smallest ``|bearing - yaw - offset|`` being ``d1 <= d2``, the boundary
    between those two radios lies ``(d2 - d1) / 2`` away. A single radio has its one boundary
    straight behind it (``pi - d1``). Solvers use this to keep a margin from the boundaries;
    the verifier does not need it.

    Parameters
    ----------
    bearings, yaw, offsets
        As for :func:`serving_radio`.

    Returns
    -------
    numpy.ndarray
        The broadcast shape of ``bearings`` and ``yaw``; ``inf`` without radios.
    """
    offsets = reduce_angle(offsets)
    relative = reduce_angle(bearings) - reduce_angle(yaw)
    size = np.abs(wrap_angle(relative[..., None] - offsets))
    if size.shape[-1] == 0:
        return np.full(size.shape[:-1], np.inf)
    if size.shape[-1] == 1:
        return math.pi - size[..., 0]
    two = np.sort(size, axis=-1)[..., :2]
    return 0.5 * (two[..., 1] - two[..., 0])


def sector_boundaries(offsets: ArrayLike) -> NDArray[np.float64]:
    """Angles, relative to the yaw, where the serving radio changes.

    For each pair of circularly adjacent boresights this is their angular midpoint. A
    neighbour at bearing ``beta`` changes radio when ``beta - yaw`` crosses one of them. A
    single radio has one boundary, straight behind it.

    Parameters
    ----------
    offsets
        Mounting offsets (radians), shape ``(M,)``.

    Returns
    -------
    numpy.ndarray
        Boundary angles in ``[0, 2 pi)``, sorted, shape ``(M,)``.
    """
    ordered = np.sort(np.mod(np.asarray(offsets, dtype=float), TWO_PI))
    following = np.roll(ordered, -1)
    gaps = np.mod(following - ordered, TWO_PI)
    gaps[gaps == 0.0] = TWO_PI  # a single radio: the gap is the full turn
    return np.sort(np.mod(ordered + gaps / 2.0, TWO_PI))


def symmetry_period(offsets: ArrayLike, tol: float = 1e-9) -> float:
    """Smallest yaw rotation that maps the radio layout onto itself.

    Equally spaced radios repeat every ``2 pi / M``; an irregular layout only every ``2 pi``.
    Yaw searches run over ``[0, period)``.

    Parameters
    ----------
    offsets
        Mounting offsets (radians), shape ``(M,)``.
    tol
        Angular tolerance (radians) when comparing rotated layouts.

    Returns
    -------
    float
        The period in radians.
    """
    ordered = np.sort(np.mod(np.asarray(offsets, dtype=float), TWO_PI))
    count = len(ordered)
    for divisor in range(count, 1, -1):
        if count % divisor:
            continue
        period = TWO_PI / divisor
        rotated = np.sort(np.mod(ordered + period, TWO_PI))
        gap = np.abs(wrap_angle(rotated - ordered))
        if np.all(gap <= tol):
            return period
    return TWO_PI


def on_degree_grid(radians: float) -> float:
    """The radian value of the nearest whole-float degree value.

    Files store angles in degrees and the code works in radians, but not every radian float
    is ``math.radians`` of some degree float (around 59 rad the degree floats are too sparse).
    Angles kept in configurations are therefore snapped, by at most an ulp or two, to values
    that are, so that a write and a read give back the same float. Values already on the grid
    are returned unchanged.
    """
    return math.radians(degrees_exact(radians))


def degrees_exact(radians: float) -> float:
    """Degrees that convert back to exactly the same radians.

    ``math.radians(math.degrees(x))`` can differ from ``x`` in the last bit. For an ``x`` on
    the degree grid (see :func:`on_degree_grid`) this returns the float ``d`` nearest
    ``degrees(x)`` with ``radians(d) == x``, found within a few ulps.

    Parameters
    ----------
    radians
        An angle in radians.

    Returns
    -------
    float
        An angle in degrees with ``math.radians(result) == radians`` whenever ``radians`` is on
        the degree grid; otherwise the nearest degree value.
    """
    guess = math.degrees(radians)
    if not math.isfinite(guess) or math.radians(guess) == radians:
        return guess
    below = above = guess
    for _ in range(64):
        below = math.nextafter(below, -math.inf)
        if math.radians(below) == radians:
            return below
        above = math.nextafter(above, math.inf)
        if math.radians(above) == radians:
            return above
    return guess
