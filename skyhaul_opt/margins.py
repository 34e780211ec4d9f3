"""Margins that solvers keep from the edges where a verdict changes (never used by the verifier).

A configuration is on an *edge* when an arbitrarily small change of a yaw or a position
changes what the verifier says: a neighbour exactly on a sector boundary (the serving radio
flips), or a link whose raw capacity is exactly the connectivity threshold (the link
vanishes), or a radio loaded exactly to its capacity. Exact optimization lands there
naturally: Solve_Orient's continuous optimum sits at breakpoints, and hop lengths taken as
``max_range`` of a demand make the capacity equal to the demand. Solvers therefore keep the
margins below, so that every reported configuration keeps its verdict and its ``lambda``
(to 1e-6) under a 1e-6 deg yaw or a 1e-6 m position perturbation. The verifier judges with the
exact rule (:func:`skyhaul_opt.geometry.serving_radio`) and its own documented tolerances
(:mod:`skyhaul_opt.verifier.tolerances`), so that it stays independent of the solvers.

How large a perturbation can move things (reference profile ``wap60g-paper``; UAVs are at
least the safety distance apart, 10 m by default, and never less than 1 m):

- a 1e-6 m shift of either end moves a bearing by at most ``2e-6 / 10`` rad = 1.1e-5 deg at
  10 m (1.1e-4 deg at 1 m); with the 1e-6 deg yaw change, an off-boresight angle moves by at
  most ~1.2e-5 deg (1.2e-4 deg at 1 m);
- the capacity moves by at most ``|dC/dD| dD + sum_ends |dC/du| du`` with ``|dC/dD| <= 2 |a| D +
  |c| u`` (< 20 Mbps/m within range) and ``|dC/du| <= 2 |b| u + |c| D + |e|`` (< 45 Mbps/deg):
  below 1.2e-3 Mbps, and below 1e-4 Mbps at realistic link lengths and angles.

Hence :data:`SECTOR_MARGIN_RAD` (1e-3 deg, 80 times the worst angular move at 10 m, 8 times
at 1 m) and :data:`CAPACITY_MARGIN_MBPS` (0.1 Mbps, 80 times the worst capacity move); radios
are planned on :func:`planned_capacity` (raw capacity less that margin, at most the cap), so
that loads which fit keep fitting, while a demand equal to the cap, on the flat clipped part of
the model, still fits exactly. All are negligible for the plan itself: 1e-3 deg off a
boresight costs < 0.05 Mbps, and 0.1 Mbps of capacity shortens the aligned range at the 100 Mbps
threshold by 2 cm of its 400 m.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from skyhaul_opt.capacity.profile import RadioProfile
from skyhaul_opt.geometry import sector_clearance, serving_radio, wrap_angle
from skyhaul_opt.instance.model import GS_ID, Instance

if TYPE_CHECKING:
    from skyhaul_opt.configuration.model import Configuration

#: Every neighbour a solver's configuration uses lies at least this far (radians) from every
#: sector boundary of the radio layout that serves it: 1e-3 deg.
SECTOR_MARGIN_RAD = math.radians(1e-3)

#: Every link a solver's configuration uses has a raw capacity at least the connectivity
#: threshold plus this (Mbps), and a capacity at least its load plus this.
CAPACITY_MARGIN_MBPS = 0.1


def sector_clear(clearance: ArrayLike) -> NDArray[np.bool_]:
    """Whether sector clearances (radians) keep the margin.

    Solvers aim at the full :data:`SECTOR_MARGIN_RAD`; checks accept half of it, so that the
    rounding of a yaw placed exactly at the margin never decides (half the margin is still 40
    times the worst angular move of a perturbation at 10 m).
    """
    return np.asarray(clearance, dtype=float) >= 0.5 * SECTOR_MARGIN_RAD


def capacity_clear(profile: RadioProfile, raw: ArrayLike) -> NDArray[np.bool_]:
    """Whether raw capacities keep the margin above the threshold (half of it, as above)."""
    return np.asarray(raw, dtype=float) >= profile.threshold + 0.5 * CAPACITY_MARGIN_MBPS


def needed_capacity(profile: RadioProfile, demand: ArrayLike) -> NDArray[np.float64]:
    """The capacity a solver plans for a link carrying ``demand`` (Mbps): with the margin.

    ``max(demand, threshold) + CAPACITY_MARGIN_MBPS``: the link exists with room to spare and
    carries its demand alone on a radio with room to spare.
    """
    return np.maximum(np.asarray(demand, dtype=float), profile.threshold) + CAPACITY_MARGIN_MBPS


def safe_range(profile: RadioProfile, demand: ArrayLike) -> NDArray | float:
    """Longest aligned hop a solver uses for ``demand``: ``max_range`` with the margin.

    Parameters
    ----------
    profile
        The capacity model.
    demand
        Traffic in Mbps (the threshold where smaller).

    Returns
    -------
    float or numpy.ndarray
        Distance in metres; ``nan`` where no distance carries the demand with the margin.
    """
    need = needed_capacity(profile, demand)
    # the raw capacity keeps the margin above the demand even at the cap: there the clipped
    # capacity is flat (exactly the cap), so a demand equal to the cap is carried robustly
    reach = np.asarray(profile.raw_range(need), dtype=float)
    result = np.where(np.asarray(demand, dtype=float) <= profile.cap, reach, np.nan)
    return float(result) if result.ndim == 0 else result


def planned_capacity(profile: RadioProfile, raw: ArrayLike) -> NDArray[np.float64]:
    """The capacity a solver counts on for a link of raw capacity ``raw`` (Mbps).

    ``min(raw - CAPACITY_MARGIN_MBPS, cap)`` where the raw capacity keeps the margin above the
    threshold, 0 elsewhere. A perturbation moves a raw capacity by far less than the margin,
    so the link's true capacity stays at least this: a radio whose loads fit these capacities
    keeps its verdict and its ``lambda``. At the cap the clipped capacity is flat, and a radio
    may be planned full (a 1000 Mbps session on a 1000 Mbps link) without losing anything.
    """
    raw = np.asarray(raw, dtype=float)
    usable = raw >= profile.threshold + CAPACITY_MARGIN_MBPS
    return np.where(usable, np.minimum(raw - CAPACITY_MARGIN_MBPS, profile.cap), 0.0)


def configuration_margins(instance: Instance, configuration: Configuration) -> tuple[float, float]:
    """How far the links that a configuration's routes use are from the edges.

    Parameters
    ----------
    instance
        The instance (radio layouts, profile).
    configuration
        Positions, yaws and routes.

    Returns
    -------
    sector : float
        The smallest angular distance (radians) of a used neighbour from a sector boundary of
        the GS or relay serving it (``inf`` when no end has sectors).
    capacity : float
        The smallest ``raw capacity - threshold`` (Mbps) over the used links.
    """
    nodes = configuration.nodes
    used = {
        frozenset(pair)
        for shares in configuration.routes.values()
        for share in shares
        for pair in zip(share.path, share.path[1:], strict=False)
    }
    sector, capacity = math.inf, math.inf
    for key in used:
        if len(key) != 2 or not key <= nodes.keys():
            continue  # malformed routes are the verifier's business
        u, v = sorted(key)
        alphas = []
        for this, other in ((u, v), (v, u)):
            a, b = nodes[this], nodes[other]
            bearing = math.atan2(b.y - a.y, b.x - a.x)
            if this in instance.application_index:
                alphas.append(float(wrap_angle(bearing - a.yaw)))
                continue
            layout = instance.ground_station if this == GS_ID else instance.relay_radios
            if layout.unlimited:
                alphas.append(0.0)
                continue
            offsets = layout.offsets_array
            sector = min(sector, float(sector_clearance(bearing, a.yaw, offsets)))
            alphas.append(float(serving_radio(bearing, a.yaw, offsets)[1]))
        dist = math.hypot(nodes[u].x - nodes[v].x, nodes[u].y - nodes[v].y)
        raw = instance.profile.raw(dist, math.degrees(alphas[0]), math.degrees(alphas[1]))
        capacity = min(capacity, float(raw) - instance.profile.threshold)
    return sector, capacity


def keeps_margins(instance: Instance, configuration: Configuration) -> bool:
    """Whether every used link keeps the sector margin and the capacity margin."""
    sector, capacity = configuration_margins(instance, configuration)
    threshold = instance.profile.threshold
    return bool(sector_clear(sector)) and bool(
        capacity_clear(instance.profile, capacity + threshold)
    )


def off_crossings(yaws: ArrayLike, crossings: ArrayLike, period: float) -> NDArray[np.float64]:
    """Candidate yaws moved off the yaws where a neighbour crosses a sector boundary.

    A yaw within :data:`SECTOR_MARGIN_RAD` of a crossing is replaced by the two yaws twice the
    margin either side of that crossing (one of them is as good as the yaw, up to a capacity
    change of < 0.1 Mbps); the others are kept as they are.

    Parameters
    ----------
    yaws
        Candidate yaws (radians).
    crossings
        Yaws at which some neighbour sits exactly on a sector boundary.
    period
        The yaw period; results lie in ``[0, period)``.

    Returns
    -------
    numpy.ndarray
        The candidates, sorted and unique.
    """
    yaws = np.mod(np.asarray(yaws, dtype=float).ravel(), period)
    crossings = np.mod(np.asarray(crossings, dtype=float).ravel(), period)
    if not len(crossings) or not len(yaws):
        return np.unique(yaws)
    signed = np.remainder(yaws[:, None] - crossings[None, :] + period / 2, period) - period / 2
    nearest = np.argmin(np.abs(signed), axis=1)
    near = np.abs(signed[np.arange(len(yaws)), nearest]) < SECTOR_MARGIN_RAD
    centre = crossings[nearest[near]]
    moved = np.concatenate([centre - 2 * SECTOR_MARGIN_RAD, centre + 2 * SECTOR_MARGIN_RAD])
    return np.unique(np.mod(np.concatenate([yaws[~near], moved]), period))
