"""Load balancing across GS sectors (stage 2 of the radial step) and its building blocks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skyhaul_opt.geometry import serving_radio
from skyhaul_opt.heuristics.radial import plan_at, radial_step
from skyhaul_opt.heuristics.sector_balance import (
    ChainOptions,
    balance,
    chain_options,
    peak_estimate,
)
from skyhaul_opt.heuristics.zigzag import half_turn, hop_length
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.instance.model import GS_ID
from skyhaul_opt.margins import planned_capacity, safe_range
from skyhaul_opt.verifier import verify

# Three heavy applications (id, r m, bearing deg, demand Mbps); see the test's docstring.
HEAVY = (("A1", 50.0, 0.0, 940.0), ("A2", 100.0, 60.0, 550.0), ("B", 150.0, 115.0, 600.0))
BOUNDARY = "B"


def _document(apps):
    return {
        "name": "balance-only-boundary-move",
        "radio_profile": "wap60g-paper",
        "ground_station": {"radios": 3},
        "relays": {"radios": 3},
        "applications": [
            {"id": i, "r": r, "theta_deg": t, "demand_mbps": d} for i, r, t, d in apps
        ],
    }


@pytest.fixture(scope="module")
def boundary_instance():
    return instance_from_document(_document(HEAVY))


def _first_relay_bearing(instance, configuration, app_id: str) -> float:
    """Bearing from the GS to the node its chain's first hop reaches."""
    session = next(s for s in instance.sessions if s.app == app_id)
    path = list(configuration.path(session.id))
    if path[0] != GS_ID:
        path.reverse()
    node = configuration.nodes[path[1]]
    return math.atan2(node.y, node.x)


def test_construction_premises_hold_numerically(boundary_instance):
    """The facts the construction below rests on, computed from the instance itself.

    (1) Every demand exceeds half the radio cap, so no two of the three heavy sessions share
    a GS radio (each needs more than half of its radio's time on any link). (2) The three
    bearings span 115 deg < 120 deg, the sector width of three evenly spaced radios. (3) A1's
    940 Mbps cannot be carried by a first hop 30 deg or more off a GS boresight, even at the
    safety distance, the shortest hop a verified configuration can have (the planned capacity
    falls with distance and with the angle). (4) Relay chains bend by ``delta`` = 30 deg.
    """
    instance = boundary_instance
    profile = instance.profile
    assert all(instance.app_load(a.id) > profile.cap / 2 for a in instance.applications)
    bearings = sorted(math.degrees(a.theta) for a in instance.applications)
    assert bearings[-1] - bearings[0] == pytest.approx(115.0)
    shortest = instance.flight.safety_distance
    a1 = instance.app_load("A1")
    assert float(planned_capacity(profile, profile.raw(shortest, 30.0, 0.0))) < a1
    distances, angles = np.meshgrid(np.linspace(shortest, 300, 60), np.linspace(30, 180, 60))
    assert (planned_capacity(profile, profile.raw(distances, angles, 0.0)) < a1).all()
    assert math.degrees(half_turn(instance.relay_radios)) == pytest.approx(30.0)


def test_only_moving_the_boundary_session_to_the_next_radio_reaches_the_target(
    boundary_instance,
):
    """Stage 1 fails at every yaw; stage 2 succeeds by serving B from the neighbouring radio.

    Construction (3 GS radios 120 deg apart, 3-radio relays, so zig-zag chains whose first
    hop starts at most ``delta`` = 30 deg off the application's bearing): A1 at 0 deg (940
    Mbps, 50 m), A2 at 60 deg (550 Mbps, 100 m), B at 115 deg (600 Mbps, 150 m).

    *Stage 1 cannot work.* Each demand exceeds half the 1000 Mbps cap, so the three sessions
    need three different GS radios; but stage 1 assigns a session to the radio whose sector
    holds its application's bearing, and the bearings lie within 115 deg < 120 deg, so every
    yaw puts two of them in one sector.

    *Stage 2 can, and only by moving B.* The first hops lie at A1 in [-30, 30], A2 in [30, 90],
    B in [85, 145]; to reach three sectors they need both sector boundaries ``m - 60`` and
    ``m + 60`` (middle boresight ``m``) inside that 175-deg arc, and then only A1 can lie below
    ``m - 60`` and only B above ``m + 60``. A1 is served ``f - (m - 120) >= 90 - m`` off its
    boresight, which its 940 Mbps allows only below 30 deg: so ``m > 60`` (A1's chain bends
    outwards by the full 30 deg). Then B's bearing, 115 < ``m + 60``, lies in the middle
    sector while its first hop lies in the next one (B bends outwards across the boundary, 5
    to 30 deg away), and A1 (0 > ``m - 60``) and A2 stay in the sectors of their bearings.
    """
    instance = boundary_instance
    assert radial_step(instance, 1.0, balance=False) is None
    assert radial_step(instance, 1.0, balance=False, search="exhaustive") is None
    for yaw in np.radians(np.arange(0.0, 120.0, 0.5)):
        assert plan_at(instance, float(yaw), 1.0) is None

    result = radial_step(instance, 1.0)
    assert result is not None and result.balanced
    report = verify(instance, result.configuration, target=1.0)
    assert report.feasible, report.reasons

    offsets = instance.ground_station.offsets_array
    yaw = result.configuration.ground_station.yaw
    home, first = {}, {}
    for app in instance.applications:
        home[app.id] = int(serving_radio(app.theta, yaw, offsets)[0])
        bearing = _first_relay_bearing(instance, result.configuration, app.id)
        first[app.id] = int(serving_radio(bearing, yaw, offsets)[0])
    assert {a for a in home if first[a] != home[a]} == {BOUNDARY}
    assert len(set(first.values())) == 3  # one GS radio per heavy session


def test_one_hop_options_are_served_by_the_home_radio(boundary_instance):
    """A one-hop option starts on the application's own bearing: its radio is the home one."""
    instance = boundary_instance
    offsets = instance.ground_station.offsets_array
    thetas = np.array([a.theta for a in instance.applications])
    for yaw in np.radians([0.0, 17.0, 42.5, 77.0, 101.0]):
        options = chain_options(instance, float(yaw), 1.0)
        assert options is not None
        home, _ = serving_radio(thetas, float(yaw), offsets)
        single = np.flatnonzero(options.hops == 1)
        assert len(single) == 2  # one per bend side
        for o in single:
            assert (options.radio[:, o] == home).all()


def test_options_whose_later_hops_exceed_the_safe_range_are_not_allowed():
    """A chain whose hops are longer than the safe range of its load gets an inf share.

    A 800 Mbps application 600 m out: its safe range (~192 m) excludes the 2- and 3-hop
    chains (346 m and 227 m hops); with the GS aimed at it, longer chains are allowed.
    """
    instance = instance_from_document(_document([("FAR", 600.0, 0.0, 800.0)]))
    delta = half_turn(instance.relay_radios)
    reach = float(safe_range(instance.profile, instance.app_load("FAR")))
    options = chain_options(instance, 0.0, 1.0)
    assert options is not None
    lengths = np.array([hop_length(600.0, int(n), delta) for n in options.hops])
    too_long = (options.hops > 1) & (lengths > reach)
    assert too_long[(options.hops == 2) | (options.hops == 3)].all()
    assert np.isinf(options.share[0, too_long]).all()
    assert np.isfinite(options.share[0, (options.hops > 1) & ~too_long]).any()


def _options(radio, share, hops) -> ChainOptions:
    hops = np.asarray(hops)
    return ChainOptions(hops, np.ones(len(hops)), np.asarray(radio), np.asarray(share, dtype=float))


def test_balance_gives_up_when_even_the_smallest_shares_do_not_fit():
    """None when a chain needs more than a radio on every option, or when they cannot pack.

    Three chains that each need at least 0.6 of a radio cannot share two radios.
    """
    alone = _options([[0, 1]], [[1.2, 1.05]], [1, 2])
    assert balance(alone, 2) is None
    crowded = _options([[0, 1]] * 3, [[0.6, 0.7]] * 3, [1, 2])
    assert balance(crowded, 2) is None
    pair = _options([[0, 1]] * 2, [[0.6, 0.7]] * 2, [1, 2])
    assert list(balance(pair, 2)) in ([0, 1], [1, 0])


def test_balance_relieves_an_overloaded_radio_at_the_least_cost():
    """Both chains start on radio 0 (1.2); moving chain 1 to radio 1 relieves it all.

    Chain 0's extra hop would relieve only 0.1 for the same cost: the greedy moves chain 1,
    and no hop can then be taken away again without overloading radio 0.
    """
    options = _options([[0, 0], [0, 1]], [[0.6, 0.5], [0.6, 0.7]], [1, 2])
    assert list(balance(options, 2)) == [0, 1]


def test_peak_estimate_by_hand():
    """Longest first, each chain to the radio where its smallest share leaves the least load.

    Smallest shares per radio: chain 0 (0.5, 0.7), chain 1 (0.3, 0.35), chain 2 (-, 0.2).
    Chain 0 goes to radio 0 (0.5); chain 1 to radio 1 (0.35 < 0.8); chain 2 to radio 1
    (0.55): the peak is 0.55, not the 0.8 of putting chain 1 on its smallest share.
    """
    options = _options(
        [[0, 1, 0], [0, 1, 1], [1, 1, 1]],
        [[0.5, 0.7, 0.9], [0.3, 0.35, 0.4], [0.6, 0.2, np.inf]],
        [1, 2, 3],
    )
    assert peak_estimate(options, 2) == pytest.approx(0.55)
    assert peak_estimate(options, 3) == pytest.approx(0.55)
