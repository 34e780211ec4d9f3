"""The sized chain builder is exact: it equals brute force over hop positions on fine grids."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from skyhaul_opt.heuristics.lns.sized_chain import (
    SizedChain,
    fewest_hops,
    reach,
    sized_chain_points,
)

STEP = 1.0  # grid step of the brute force (m)


def _line_brute(distance: int, first_max: float, other_max: float, shortest: float):
    """Fewest hops, then shortest first hop, with relays on the integer points of ``[0, D]``."""
    best = {distance: 0}  # hops from each grid point to the end
    points = range(distance, -1, -1)
    for p in points:
        if p == distance:
            continue
        options = [
            best[q] + 1
            for q in range(p + 1, distance + 1)
            if shortest <= q - p <= other_max and q in best
        ]
        if options:
            best[p] = min(options)
    found = None
    for first in range(1, distance + 1):
        if not (shortest <= first <= first_max):
            continue
        if first == distance:
            candidate = (1, first)
        elif first in best:
            candidate = (best[first] + 1, first)
        else:
            continue
        found = candidate if found is None or candidate < found else found
    return found


def _chains():
    rng = np.random.default_rng(7)
    for _ in range(40):
        distance = int(rng.integers(40, 400))
        other = float(rng.uniform(25, 160)) + 0.5  # off the grid: rounding never ties
        first = float(rng.uniform(12, other)) + 0.25
        yield distance, first, other


def test_straight_chains_equal_line_brute_force():
    """Straight chains: the builder equals brute force on a 1 m line grid on >= 30 of 40.

    On every chain its hops lie between brute force on the grid and brute force with every
    limit relaxed by a step (rounding relays to the grid moves each hop by at most a step),
    its first hop likewise; where the two grids agree the builder equals brute force.
    """
    shortest = 10.0
    tight = 0
    for distance, first_max, other_max in _chains():
        chain = fewest_hops(float(distance), first_max, other_max, 0.0, shortest)
        brute = _line_brute(distance, first_max, other_max, shortest)
        relaxed = _line_brute(distance, first_max + STEP, other_max + STEP, shortest - STEP)
        assert chain is not None and brute is not None
        assert relaxed[0] <= chain.hops <= brute[0]
        if chain.hops == brute[0]:
            assert chain.lengths[0] <= brute[1] + 1e-9
        if relaxed[0] == chain.hops:
            assert relaxed[1] - STEP <= chain.lengths[0]
        tight += relaxed[0] == brute[0]
        assert all(shortest - 1e-9 <= x <= other_max * (1 + 1e-12) for x in chain.lengths[1:])
        assert chain.lengths[0] <= first_max * (1 + 1e-12)
        assert math.isclose(reach(chain.lengths, 0.0), distance, rel_tol=1e-9)
    assert tight >= 30


def _zigzag_brute(distance, first_max, other_max, delta, shortest, step, hops_max=4):
    """Fewest hops, then shortest first hop, over hop lengths on a grid (up to 4 hops).

    Every combination of the later hops is tried with every first hop, as arrays: a chain
    ``(L1, L2, ...)`` reaches ``hypot((odd + even) cos d, (odd - even) sin d)``, with ``odd``
    the sum of hops 1, 3, ... and ``even`` of hops 2, 4, ... (what ``reach`` computes).
    """
    firsts = np.arange(shortest, first_max + 1e-9, step)
    others = np.arange(shortest, other_max + 1e-9, step)
    cos, sin = math.cos(delta), math.sin(delta)
    for hops in range(1, hops_max + 1):
        if hops == 1:
            ok = np.abs(firsts - distance) <= step
        else:
            rest = np.array(list(itertools.product(others, repeat=hops - 1)))  # hops 2, 3, ...
            odd = firsts[None, :] + rest[:, 1::2].sum(axis=1)[:, None]
            even = rest[:, 0::2].sum(axis=1)[:, None]
            ok = np.zeros(len(firsts), dtype=bool)
            for rows in np.array_split(np.arange(len(rest)), max(1, len(rest) // 20000)):
                value = np.hypot((odd[rows] + even[rows]) * cos, (odd[rows] - even[rows]) * sin)
                ok |= (value >= distance).any(axis=0)
        if ok.any():
            return hops, float(firsts[ok][0])
    return None


@pytest.mark.parametrize("seed", range(12))
def test_zigzag_chain_equals_length_brute_force(seed):
    """Zig-zag chains (three radios): hops and first hop match brute force on a length grid.

    Brute force runs over hop lengths on a 2 m grid, with the limits relaxed by a step as the
    lower side, as for straight chains.
    """
    rng = np.random.default_rng(100 + seed)
    delta = math.radians(30.0)
    other = float(rng.uniform(60, 120)) + 0.3
    first = float(rng.uniform(20, other)) + 0.1
    distance = float(rng.uniform(first + 5, 3.2 * other * math.cos(delta)))
    shortest, step = 10.0, 2.0
    chain = fewest_hops(distance, first, other, delta, shortest)
    brute = _zigzag_brute(distance, first, other, delta, shortest, step)
    relaxed = _zigzag_brute(distance, first + step, other + step, delta, shortest, step)
    assert chain is not None and brute is not None and relaxed is not None
    assert relaxed[0] <= chain.hops <= brute[0]
    if relaxed[0] == brute[0]:
        assert relaxed[1] - step <= chain.lengths[0] <= brute[1] + 1e-9
    assert math.isclose(reach(chain.lengths, delta), distance, rel_tol=1e-9)


def test_first_hop_limit_shortens_only_the_first_hop():
    """exp1-far's shape: a short first hop, then one long hop to the application."""
    chain = fewest_hops(360.0, 90.0, 300.0, 0.0, 10.0)
    assert chain.hops == 2
    assert chain.lengths == pytest.approx((60.0, 300.0))


def test_infeasible_chains_are_none():
    """No chain: a first-hop limit below the shortest hop, or later hops that cannot advance."""
    assert fewest_hops(100.0, 5.0, 50.0, 0.0, 10.0) is None
    assert fewest_hops(100.0, 50.0, 5.0, 0.0, 10.0) is None
    assert fewest_hops(100.0, 150.0, 5.0, 0.0, 10.0) == SizedChain((100.0,))
    # one hop is too long for the first-hop limit, two of at least 100 m overshoot
    assert fewest_hops(180.0, 150.0, 100.0, 0.0, 100.0) is None


@pytest.mark.parametrize("side", [1, -1])
@pytest.mark.parametrize("delta_deg", [0.0, 30.0])
def test_points_end_on_the_end_with_the_planned_hops(side, delta_deg):
    """The relays' positions realize the planned lengths, turn by 2 delta, and end on the end."""
    delta = math.radians(delta_deg)
    start, end = np.array([5.0, -3.0]), np.array([180.0, 240.0])
    chain = fewest_hops(float(np.hypot(*(end - start))), 40.0, 90.0, delta, 10.0)
    points = sized_chain_points(start, end, chain, delta, side)
    nodes = np.vstack([start, points, end])
    hops = np.hypot(*np.diff(nodes, axis=0).T)
    assert hops == pytest.approx(chain.lengths, rel=1e-9)
    turns = np.diff(np.unwrap(np.arctan2(*np.diff(nodes, axis=0).T[::-1])))
    assert np.abs(turns) == pytest.approx(np.full(len(turns), 2 * delta), abs=1e-9)
