"""Solve_Orient: the yaw of one UAV that best serves its neighbours (DESIGN §4).

For a UAV ``l`` at a fixed position with neighbours ``b``, fixed neighbour yaws (so fixed
off-boresight angles at the neighbours' ends) and a load ``T_b`` on each link, choose the yaw
and the time shares that maximize the worst sector's satisfaction. For a fixed yaw the
problem separates by sector; in sector ``m`` with neighbours ``S_m``::

    max lambda  s.t.  gamma_b C_b >= lambda T_b,  sum_b gamma_b <= 1
    =>  lambda_m = 1 / sum_{b in S_m} T_b / C_b,   gamma_b = lambda_m T_b / C_b

(infinite for an empty sector). The paper prints ``prod(T/C) / sum_b prod(T/C) / (T_b/C_b)``,
which equals ``1 / sum_b C_b / T_b``: the fractions are inverted (see docs/design-notes.md).

The yaw is ``argmax min_m lambda_m`` over ``[0, period)``, maximized exactly over the
continuous yaw by :mod:`.yaw_search`.

References
----------
R. K. Sheshadri et al., "SkyHaul", section "SkyHaul Design", Solve_Orient.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from skyhaul_opt.capacity.profile import RadioProfile
from skyhaul_opt.heuristics.neighbourhood import Neighbourhood, neighbourhood, worst_sector
from skyhaul_opt.heuristics.yaw_search import candidate_yaws
from skyhaul_opt.instance.model import RadioLayout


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
    hood = neighbourhood(position, layout, neighbours, far_alpha, loads, profile)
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
    hood = neighbourhood(position, layout, neighbours, far_alpha, loads, profile)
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
    hood = neighbourhood(position, layout, neighbours, far_alpha, loads, profile)
    if layout.unlimited or len(hood.bearings) == 0:
        return _orientation(hood, 0.0)
    period = layout.period
    candidates = candidate_yaws(hood, period)
    if candidates.size == 0:
        return _orientation(hood, 0.0)
    candidates = np.mod(candidates, period)
    values = hood.lam(candidates)
    best = values.max()
    if best <= 0:
        return _orientation(hood, 0.0)
    near = values >= best * (1 - 1e-12)
    return _orientation(hood, float(candidates[near].min()))


def _orientation(hood: Neighbourhood, yaw: float) -> Orientation:
    radio, alpha, capacity = hood.links(np.array([yaw]))
    worst, own = worst_sector(radio, capacity, hood.loads)
    with np.errstate(divide="ignore", invalid="ignore"):
        share = np.where(capacity[0] > 0, own[0] * hood.loads / capacity[0], 0.0)
    share = np.where(np.isfinite(share), share, 0.0)
    return Orientation(float(yaw), float(worst[0]), radio[0], alpha[0], capacity[0], share)
