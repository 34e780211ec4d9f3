"""Load balancing across GS sectors: the radial step's plans when no yaw serves every sector.

The radial step of :mod:`.radial` plans each GS sector on its own: the applications whose
bearings lie in a radio's sector share that radio, and a yaw whose sector cannot carry its
sessions is rejected. But a zig-zag chain's first hop starts ``delta - twist`` off the
application's bearing (:mod:`.zigzag`), towards one side or the other: with sectors narrower
than about ``2 delta`` (many GS radios), the first hop of a chain is often served by the
*neighbouring* radio, and which one depends on the chain's hop count and bend side.

Here the choice of every chain is made jointly for all radios at one GS yaw. Each chain has
options ``(hops, side)``; each option's first hop has a bearing, hence a serving radio (the
geometry's rule, :func:`~skyhaul_opt.geometry.serving_radio`, with the sector margin kept), and
a share of that radio's time (its load over the planned capacity of the first hop). Options
whose later hops cannot carry the load are dropped. Then, greedily:

1. every chain starts with its cheapest option (fewest hops, then smallest share);
2. while a radio is overloaded, the option change that removes the most overload per relay
   added is made: a chain on an overloaded radio takes more hops (shorter first hops, the
   paper's relief), bends to the other side, or moves to a neighbouring radio;
3. when no change lowers the overload, the yaw is given up; once every radio fits, chains take
   away hops again while every radio still fits.

Like the sector planner's, the plans are then realized and verified (:func:`.radial.realize`).

References
----------
R. K. Sheshadri et al., "SkyHaul", Alg. 1 (load balancing across GS sectors).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import cast

import numpy as np

from skyhaul_opt.geometry import sector_boundaries, serving_radio, wrap_angle
from skyhaul_opt.heuristics.sector_planner import ChainPlan
from skyhaul_opt.heuristics.zigzag import first_hops, half_turn
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.margins import SECTOR_MARGIN_RAD, planned_capacity, safe_range

_DEG = 180.0 / math.pi


@dataclass(frozen=True)
class ChainOptions:
    """Every chain's options: hops, side, serving radio and share (inf: not allowed)."""

    hops: np.ndarray  # (O,) hop count of each option column
    side: np.ndarray  # (O,)
    radio: np.ndarray  # (K, O)
    share: np.ndarray  # (K, O)


def chain_options(instance: Instance, yaw: float, target: float) -> ChainOptions | None:
    """The options of every chain at one GS yaw; ``None`` when a session has no safe range."""
    profile = instance.profile
    delta = half_turn(instance.relay_radios)
    apps = instance.applications
    loads = np.array([target * instance.app_load(a.id) for a in apps])
    reach = np.asarray(safe_range(profile, loads), dtype=float).reshape(-1)
    if not np.isfinite(reach).all():
        return None
    shortest = max(instance.flight.safety_distance, 1.0)
    radius = np.array([a.radius for a in apps])
    theta = np.array([a.theta for a in apps])
    top = max(2, math.ceil(float(radius.max()) / shortest))
    counts = np.arange(1, top + 1)
    sides = [1.0] if delta == 0 else [1.0, -1.0]
    hops = np.concatenate([counts for _ in sides])
    side = np.concatenate([np.full(len(counts), s) for s in sides])
    length, offset = first_hops(radius, hops, delta)
    single = hops[None, :] == 1
    bearing = theta[:, None] + side[None, :] * offset
    layout = instance.ground_station
    radio, alpha = serving_radio(bearing, yaw, layout.offsets_array)
    raw = profile.raw(length, np.abs(alpha) * _DEG, 0.0)
    capacity = planned_capacity(profile, raw)
    interior = single | (length <= reach[:, None] * (1 + 1e-12))
    edge = _near_boundary(bearing, yaw, layout.offsets_array)
    allowed = interior & (capacity > 0) & ~edge
    with np.errstate(divide="ignore"):
        share = np.where(allowed, loads[:, None] / np.where(capacity > 0, capacity, 1.0), np.inf)
    if delta == 0:
        share = np.where(single | (side[None, :] > 0), share, np.inf)
    return ChainOptions(hops, side, radio, share)


def _near_boundary(bearing: np.ndarray, yaw: float, offsets: np.ndarray) -> np.ndarray:
    """Whether a first hop starts within the sector margin of a sector boundary."""
    boundaries = sector_boundaries(offsets)
    gaps = np.abs(wrap_angle(bearing[..., None] - yaw - boundaries))
    # the bearings passed are 2-D: the reduction is an array, not a scalar
    return cast("np.ndarray", (gaps < 2 * SECTOR_MARGIN_RAD).any(axis=-1))


def _overload(totals: np.ndarray) -> float:
    return float(np.maximum(totals - 1.0, 0.0).sum())


def balance(options: ChainOptions, radios: int) -> np.ndarray | None:
    """The option column of every chain such that every radio fits; ``None`` if stuck."""
    share, radio, cost = options.share, options.radio, options.hops - 1
    count = share.shape[0]
    finite = np.isfinite(share)
    if not finite.any(axis=1).all():
        return None
    rank = np.where(finite, cost[None, :] * 1e6 + np.where(finite, share, 0.0), np.inf)
    choice = np.argmin(rank, axis=1)
    rows = np.arange(count)
    totals = np.bincount(radio[rows, choice], weights=share[rows, choice], minlength=radios)
    weight = np.where(finite, share, 0.0)
    for _ in range(count * share.shape[1]):
        excess = np.maximum(totals - 1.0, 0.0)
        before = float(excess.sum())
        if before <= 0.0:
            return _fewer_hops(options, choice, totals)
        here = radio[rows, choice]
        current = share[rows, choice]
        # the overload without chain k, then with chain k on each of its options
        alone = totals[here] - current
        without = before - excess[here] + np.maximum(alone - 1.0, 0.0)
        base = totals[radio] - np.where(radio == here[:, None], current[:, None], 0.0)
        after = (
            without[:, None] - np.maximum(base - 1.0, 0.0) + np.maximum(base + weight - 1.0, 0.0)
        )
        relief = np.where(finite, before - after, 0.0)
        relief[rows, choice] = 0.0
        relief[totals[here] <= 1.0] = 0.0  # only chains on an overloaded radio move
        useful = relief > 1e-12
        if not useful.any():
            return None
        added = cost[None, :] - cost[choice][:, None]
        score = np.where(useful, added / np.where(useful, relief, 1.0), np.inf)
        k, o = np.unravel_index(int(np.argmin(score)), score.shape)
        totals[here[k]] -= current[k]
        totals[radio[k, o]] += share[k, o]
        choice[k] = o
    return None


def _fewer_hops(options: ChainOptions, choice: np.ndarray, totals: np.ndarray) -> np.ndarray:
    """Take hops away (cheaper options) while every radio still fits."""
    share, radio, cost = options.share, options.radio, options.hops - 1
    for k in range(share.shape[0]):
        for o in np.argsort(cost, kind="stable"):
            if cost[o] >= cost[choice[k]]:
                break
            if not np.isfinite(share[k, o]):
                continue
            trial = totals.copy()
            trial[radio[k, choice[k]]] -= share[k, choice[k]]
            trial[radio[k, o]] += share[k, o]
            if (trial <= 1.0).all():
                choice[k], totals = o, trial
                break
    return choice


#: A yaw whose estimated peak radio load exceeds this is not balanced at all: on the
#: paradise-enough suite the greedy balanced 1 of 593 such yaws (and 276 of 844 others).
PEAK_SKIP = 1.2


def peak_estimate(options: ChainOptions, radios: int) -> float:
    """The peak radio load of a longest-first assignment with each chain's smallest shares.

    Each chain, largest first, goes to the radio where its smallest share leaves the lowest
    load (LPT). Not a bound: a cheap estimate of how far from fitting the yaw is.
    """
    best = np.full((options.share.shape[0], radios), np.inf)
    for m in range(radios):
        best[:, m] = np.where(options.radio == m, options.share, np.inf).min(axis=1)
    totals = np.zeros(radios)
    for k in np.argsort(-best.min(axis=1), kind="stable"):
        trial = totals + best[k]
        m = int(np.argmin(trial))
        totals[m] = trial[m]
    return float(totals.max())


def plans_from(
    instance: Instance, options: ChainOptions
) -> tuple[dict[str, ChainPlan], dict[str, int]] | None:
    """Balanced chain plans from the options of one yaw, or ``None`` when stuck."""
    choice = balance(options, len(instance.ground_station.offsets_array))
    if choice is None:
        return None
    plans, radio = {}, {}
    for k, app in enumerate(instance.applications):
        o = int(choice[k])
        plans[app.id] = ChainPlan(int(options.hops[o]), int(options.side[o]))
        radio[app.id] = int(options.radio[k, o])
    return plans, radio


def balanced_plan_at(
    instance: Instance, yaw: float, target: float
) -> tuple[dict[str, ChainPlan], dict[str, int]] | None:
    """Balanced chain plans at one GS yaw (see the module docstring).

    Parameters
    ----------
    instance
        The instance (a GS with finitely many radios).
    yaw
        The GS yaw (radians).
    target
        The satisfaction every session must reach.

    Returns
    -------
    tuple or None
        ``(plans, radio)``: each application's chain plan and the GS radio that serves its
        first hop; ``None`` when the radios cannot be balanced.
    """
    options = chain_options(instance, yaw, target)
    return None if options is None else plans_from(instance, options)
