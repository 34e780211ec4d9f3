"""Shared trunks: two applications' chains merged near their junction, split further out.

Two applications whose chains leave the same node (their junction: the GS, or a relay they
both use) on close bearings can share relays: a *trunk* from the junction to a split relay
``S`` carries both applications' traffic, and a *branch* from ``S`` runs to each application.
This is the capacity-aware Steiner tree of three terminals (junction, A, B): a trunk hop
carrying both loads is at most ``safe_range(target * (T_A + T_B))`` long, a branch hop
``safe_range(target * T_A)`` (its first hop leaves ``S``, whose radio the two branches may
share, so it is tried at the trunk's length too). The number of relays of a segment of length
``L`` with hop limit ``R`` is about ``L / R``, so ``S`` is the weighted Fermat point minimizing
``|JS| / R_trunk + |SA| / R_A + |SB| / R_B`` (Weber's problem, solved by Nelder-Mead from the
centroid); each segment then gets the fewest sized hops (:mod:`.sized_chain`).

:func:`trunk_trials` yields the trials whose relay count is lower than the two tails they
replace; the search keeps one only when the verifier accepts it.

References
----------
Weber, A. (1909), "Über den Standort der Industrien"; the weighted Fermat point of three
terminals. Capacity-aware Steiner trees for relay placement: Lloyd and Xue (2007), "Relay node
placement in wireless sensor networks", IEEE Trans. Computers 56(1).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import cast

import numpy as np
from scipy.optimize import minimize

from skyhaul_opt.heuristics.lns.moves import (
    exclusive_tail,
    relay_placer,
    routes_with_tail,
    settle,
    yaw_chain,
)
from skyhaul_opt.heuristics.lns.sized_chain import SizedChain, fewest_hops, sized_chain_points
from skyhaul_opt.heuristics.working import Working
from skyhaul_opt.heuristics.zigzag import half_turn
from skyhaul_opt.instance.model import GS_ID
from skyhaul_opt.margins import safe_range

# Pairs whose applications are farther apart than this, seen from the junction, get no trunk.
MAX_SPREAD_DEG = 60.0


def split_point(
    junction: np.ndarray, a: np.ndarray, b: np.ndarray, weights: tuple[float, float, float]
) -> np.ndarray:
    """The weighted Fermat point of ``junction``, ``a`` and ``b``.

    Parameters
    ----------
    junction, a, b
        The three terminals ``(x, y)``.
    weights
        Relays per metre of the trunk and of each branch (``1 / hop limit``).

    Returns
    -------
    numpy.ndarray
        The point minimizing the weighted sum of distances.
    """
    terminals = np.array([junction, a, b], dtype=float)
    w = np.asarray(weights, dtype=float)

    def cost(point: np.ndarray) -> float:
        return float(w @ np.hypot(*(terminals - point).T))

    start = terminals.mean(axis=0)
    best = minimize(cost, start, method="Nelder-Mead", options={"xatol": 0.5, "fatol": 1e-6})
    return np.asarray(best.x, dtype=float)


def _segment(
    distance: float, first: float, other: float, delta: float, shortest: float
) -> SizedChain | None:
    """The fewest sized hops over ``distance`` (``None``: none reach)."""
    if distance <= 0:
        return None
    return fewest_hops(distance, min(first, other), other, delta, shortest)


def _pairs(working: Working) -> Iterator[tuple[str, str, list[str], int, list[str], int]]:
    """Application pairs with the same junction, on bearings within :data:`MAX_SPREAD_DEG`."""
    tails = {}
    for app in (a.id for a in working.instance.applications):
        found = exclusive_tail(working, app)
        if found is not None and len(found[0]) - found[1] > 2:  # at least one relay behind
            tails[app] = found
    apps = sorted(tails)
    spread = []
    for i, a in enumerate(apps):
        for b in apps[i + 1 :]:
            (chain_a, ja), (chain_b, jb) = tails[a], tails[b]
            if chain_a[ja] != chain_b[jb]:
                continue
            origin = working.position[chain_a[ja]]
            da, db = working.position[a] - origin, working.position[b] - origin
            angle = abs(
                math.remainder(math.atan2(da[1], da[0]) - math.atan2(db[1], db[0]), 2 * math.pi)
            )
            if math.degrees(angle) <= MAX_SPREAD_DEG:
                spread.append((angle, a, b))
    for _, a, b in sorted(spread):
        yield a, b, *tails[a], *tails[b]


def trunk_trials(working: Working, target: float) -> Iterator[Working]:
    """Trials that give two applications a shared trunk with fewer relays than their tails.

    Pairs come closest bearings first; per pair, the trunk's first hop is tried at the trunk's
    limit and at the shorter of the two current first hops (the junction's radio may be
    shared), and each branch's first hop at its own limit and at the trunk's.
    """
    instance = working.instance
    profile = instance.profile
    delta = half_turn(instance.relay_radios)
    shortest = 1.05 * instance.flight.safety_distance
    for a, b, chain_a, ja, chain_b, jb in _pairs(working):
        junction = chain_a[ja]
        old = set(chain_a[ja + 1 : -1]) | set(chain_b[jb + 1 : -1])
        load_a, load_b = target * instance.app_load(a), target * instance.app_load(b)
        trunk = float(safe_range(profile, load_a + load_b))
        own_a, own_b = float(safe_range(profile, load_a)), float(safe_range(profile, load_b))
        if not all(math.isfinite(v) and v > 0 for v in (trunk, own_a, own_b)):
            continue
        origin = working.position[junction]
        pa, pb = working.position[a], working.position[b]
        split = split_point(origin, pa, pb, (1 / trunk, 1 / own_a, 1 / own_b))
        current = min(
            float(np.hypot(*(working.position[chain[j + 1]] - origin)))
            for chain, j in ((chain_a, ja), (chain_b, jb))
        )
        seen = set()
        for first in sorted({trunk, min(current, trunk)}, reverse=True):
            for branch_first in sorted({trunk, own_a, own_b}, reverse=True):
                plan = _plan(
                    origin,
                    split,
                    pa,
                    pb,
                    first,
                    trunk,
                    (own_a, own_b),
                    branch_first,
                    delta,
                    shortest,
                )
                if plan is None or plan[0] >= len(old) or plan[1] in seen:
                    continue
                seen.add(plan[1])
                for side in (1, -1) if delta > 0 else (1,):
                    yield _with_trunk(working, (a, b), junction, old, split, plan[2], delta, side)


def _plan(
    origin: np.ndarray,
    split: np.ndarray,
    pa: np.ndarray,
    pb: np.ndarray,
    first: float,
    trunk: float,
    owns: tuple[float, float],
    branch_first: float,
    delta: float,
    shortest: float,
) -> tuple[int, tuple, list[SizedChain]] | None:
    """(relays, key, segments) of a trunk and two branches, or ``None`` if one cannot reach."""
    segments = [_segment(float(np.hypot(*(split - origin))), first, trunk, delta, shortest)]
    for end, own in zip((pa, pb), owns, strict=True):
        segments.append(
            _segment(float(np.hypot(*(end - split))), min(branch_first, own), own, delta, shortest)
        )
    if any(s is None for s in segments):
        return None
    sized = cast("list[SizedChain]", segments)  # none is None (checked just above)
    relays = 1 + sum(s.relays for s in sized)  # the split relay and each segment's
    return relays, tuple(s.lengths for s in sized), sized


def _with_trunk(
    working: Working,
    apps: tuple[str, str],
    junction: str,
    old: set[str],
    split: np.ndarray,
    segments: list[SizedChain],
    delta: float,
    side: int,
) -> Working:
    """The trial with ``old`` replaced by the trunk, the split relay and the two branches."""
    trial = working.copy()
    place = relay_placer(trial, old)
    origin = trial.position[junction]
    trunk = [place(p) for p in sized_chain_points(origin, split, segments[0], delta, side)]
    centre = place(split)
    branches = []
    for app, segment in zip(apps, segments[1:], strict=True):
        end = trial.position[app]
        branches.append(
            [place(p) for p in sized_chain_points(trial.position[centre], end, segment, delta, 1)]
        )
    routes = {}
    for app, branch in zip(apps, branches, strict=True):
        routes.update(routes_with_tail(trial, app, junction, [*trunk, centre, *branch]))
    trial.set_routes(routes)
    for app, branch in zip(apps, branches, strict=True):
        yaw_chain(trial, [junction, *trunk, centre, *branch, app], skip=frozenset({centre}))
    return settle(trial, [centre, *([junction] if junction != GS_ID else [])])
