"""Planar geometry of directional radios: bearings, serving radios and off-boresight angles.

Conventions (DESIGN §1): positions in metres, ``x`` east and ``y`` north of the ground-station
UAV; angles in radians inside the code, mathematical (counter-clockwise from east). A UAV with
yaw ``psi`` and radio mounting offsets ``o_m`` points radio ``m`` at ``psi + o_m``. A neighbour
at bearing ``beta`` is served by the radio whose boresight is angularly closest (ties go to the
lowest radio index); the signed difference is the off-boresight angle ``alpha``.

Every function is vectorized with numpy broadcasting.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

TWO_PI = 2.0 * math.pi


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


def serving_radio(
    bearings: ArrayLike, yaw: ArrayLike, offsets: ArrayLike
) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """Radio that serves each bearing, and the signed off-boresight angle.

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
    offsets = np.asarray(offsets, dtype=float)
    relative = np.asarray(bearings, dtype=float) - np.asarray(yaw, dtype=float)
    diffs = wrap_angle(relative[..., None] - offsets)
    radio = np.argmin(np.abs(diffs), axis=-1)
    alpha = np.take_along_axis(diffs, radio[..., None], axis=-1)[..., 0]
    return radio, alpha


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
