"""Sector relay bounds: never above the sector planner's count, at a yaw or over an interval."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from skyhaul_opt.heuristics.radial import sectors_at
from skyhaul_opt.heuristics.sector_bounds import knapsack_bound, sector_relay_bound
from skyhaul_opt.heuristics.sector_planner import SectorPlanner
from skyhaul_opt.heuristics.zigzag import half_turn
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.instance.random_instances import random_document


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**31),
    size=st.integers(1, 12),
    gs_radios=st.integers(1, 4),
    relay_radios=st.sampled_from([2, 3, 4]),
    high=st.sampled_from([60.0, 400.0, 1000.0]),
    yaw=st.floats(0.0, 2 * math.pi),
    width=st.floats(0.0, 0.2),
    target=st.sampled_from([1.0, 0.5]),
)
def test_bounds_never_exceed_the_planners_relays(
    seed, size, gs_radios, relay_radios, high, yaw, width, target
):
    """Neither bound exceeds the relays the planner deploys in a sector.

    Both the bound at the planner's own boresight and sides, and the bound over an interval
    around it with either side, on every sector of a random instance.
    """
    rng = np.random.default_rng(seed)
    document = random_document(
        rng, "r", size, 800.0, gs_radios, relay_radios, demand_mbps=(10.0, high)
    )
    instance = instance_from_document(document)
    delta = half_turn(instance.relay_radios)
    sector = sectors_at(instance, yaw)
    for m, offset in enumerate(instance.ground_station.offsets_array):
        apps = [a for a in instance.applications if sector[a.id] == m]
        boresight = yaw + float(offset)
        planner = SectorPlanner(instance, apps, boresight, target, delta)
        plans = planner.plan()
        sides = [planner.side(a) for a in apps]
        exact = sector_relay_bound(instance, apps, target, (boresight, boresight), sides)
        around = sector_relay_bound(instance, apps, target, (boresight - width, boresight + width))
        if plans is None:
            continue
        relays = sum(p.relays for p in plans)
        assert exact <= relays and around <= relays


def test_the_knapsack_bound_on_a_hand_case():
    """The knapsack bound is exact on hand cases.

    Two chains, each 0.6 of the radio with one hop and 0.3 with two: one must take two hops
    (one relay); at 0.6 each whatever the hops, no plan; an empty sector needs nothing.
    """
    hops = np.array([1, 2])
    shares = np.array([[0.6, 0.3], [0.6, 0.3]])
    assert knapsack_bound(shares, hops) == 1.0
    assert knapsack_bound(np.array([[0.6, 0.6], [0.6, 0.6]]), hops) == math.inf
    assert knapsack_bound(np.zeros((0, 2)), hops) == 0.0
