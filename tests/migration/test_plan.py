"""The three-phase plan: layers, phases, from-ground deployments, and the paper's experiment 3."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from skyhaul_opt.configuration.model import Configuration, NodePose, default_ground_station
from skyhaul_opt.errors import InputError
from skyhaul_opt.instance.model import AltitudeBand
from skyhaul_opt.migration.conflicts import conflict_graph
from skyhaul_opt.migration.moves import depot_slots
from skyhaul_opt.migration.plan import layer_sequence, plan_migration
from skyhaul_opt.migration.safety import check_separation, positions_at

PHASE_NAMES = ["to layers", "horizontal", "to operating altitude", "yaw"]
YAW_RATE_DEG_S = 30.0
EPS = 1e-9


def configuration(relays, apps=()):
    """A configuration with relays ``R1..`` at ``(x, y)`` and applications ``(id, x, y)``."""
    return Configuration(
        default_ground_station(),
        tuple(NodePose(f"R{k + 1}", x, y) for k, (x, y) in enumerate(relays)),
        tuple(NodePose(a, x, y) for a, x, y in apps),
        {},
    )


def with_band(instance, operating=60.0, spacing=14.0, floor=30.0, ceiling=120.0, error=2.0):
    """The instance with another altitude band (altitude error ``error`` m)."""
    band = AltitudeBand(operating, spacing, floor, ceiling, error)
    return dataclasses.replace(instance, altitude=band)


def independently_safe(plan, instance):
    """check_separation, re-run on the plan's legs, finds no violation."""
    trajectories = {leg.move.vehicle: leg.trajectory for leg in plan.legs}
    safety, error = instance.flight.safety_distance, instance.altitude.error
    return check_separation(trajectories, safety, altitude_error=error).safe


def assert_phases_respected(plan, instance):
    """Phases are contiguous; vehicles move only as their phase allows, within speed limits.

    Phase 1 is vertical at the start, phase 2 horizontal at the layer, phase 3 vertical at the
    end, phase 4 still; each phase lasts as long as its slowest vehicle needs; every trajectory
    starts at its move's start at t = 0 and ends at its target at the makespan.
    """
    band, flight = instance.altitude, instance.flight
    assert [name for name, _, _ in plan.phases] == PHASE_NAMES
    assert plan.phases[0][1] == 0.0
    for (_, start, end), (_, following, _) in zip(plan.phases, plan.phases[1:], strict=False):
        assert start <= end and end == following
    assert plan.phases[-1][1] <= plan.phases[-1][2]
    assert plan.makespan == plan.phases[-1][2]
    t1, t2, t3, t4 = (end for _, _, end in plan.phases)
    needs = [[], [], [], []]
    for leg in plan.legs:
        move, path = leg.move, leg.trajectory
        z0 = 0.0 if move.start_on_ground else band.operating
        z1 = 0.0 if move.end_on_ground else band.operating
        layer = leg.layer_altitude
        assert layer == pytest.approx(band.operating + leg.layer * band.layer_spacing)
        assert band.floor - EPS <= layer <= band.ceiling + EPS
        assert np.all(np.diff(path[:, 0]) >= 0)
        assert path[0].tolist() == pytest.approx([0.0, *move.start, z0])
        assert path[-1].tolist() == pytest.approx([t4, *move.end, z1])
        at = positions_at(path, np.array([t1, t2, t3]))
        expected = [[*move.start, layer], [*move.end, layer], [*move.end, z1]]
        assert np.allclose(at, expected, rtol=0, atol=1e-9)
        for t, x, y, z in path:
            if t <= t1:
                assert (x, y) == pytest.approx(move.start)
            if t1 <= t <= t2:
                assert z == pytest.approx(layer)
            if t >= t2:
                assert (x, y) == pytest.approx(move.end)
            if t >= t3:
                assert z == pytest.approx(z1)
        steps = np.diff(path, axis=0)
        for dt, dx, dy, dz in steps:
            assert math.hypot(dx, dy) <= flight.horizontal_speed * dt + 1e-6
            assert abs(dz) <= flight.climb_rate * dt + 1e-6
        needs[0].append(abs(layer - z0) / flight.climb_rate)
        needs[1].append(move.length / flight.horizontal_speed)
        needs[2].append(abs(layer - z1) / flight.climb_rate)
        turn = (math.degrees(move.yaw_end - move.yaw_start) + 180.0) % 360.0 - 180.0
        needs[3].append(abs(turn) / YAW_RATE_DEG_S)
    for (_, start, end), need in zip(plan.phases, needs, strict=True):
        assert end - start == pytest.approx(max(need), abs=1e-6)


def test_exp3_repurposed_relay_changes_layer(exp3_configurations):
    """Paper exp. 3: the relay crosses from APP1's side to APP2's above layer 0, safely.

    The two-step configurations route APP1 through the relay before and APP2 through it after;
    the relay flies 360 m along the apps' own tracks and over the GS, so it must leave the
    operating altitude: its layer is not 0. The plan is safe, with the one layer spacing of
    vertical clearance as it passes over the GS.
    """
    instance, old, new = exp3_configurations
    (before,), (after,) = old.relays, new.relays
    assert before.id in old.path("APP1") and after.id in new.path("APP2")
    plan = plan_migration(instance, old, new)
    (relay,) = [leg for leg in plan.legs if leg.move.role == "relay"]
    assert relay.move.length == pytest.approx(360.0)
    assert plan.moves.matching.bottleneck == pytest.approx(360.0)
    assert relay.layer != 0
    assert relay.layer in plan.layers_used and len(plan.layers_used) >= 2
    apps = [leg for leg in plan.legs if leg.move.role == "application"]
    assert all(app.layer != relay.layer for app in apps)  # their tracks overlap the relay's
    assert plan.safety.safe and independently_safe(plan, instance)
    band = instance.altitude  # one layer apart, both vehicles off by the error towards each other
    assert plan.safety.min_separation == pytest.approx(band.layer_spacing - 2 * band.error)
    assert_phases_respected(plan, instance)


def test_layer_sequence_alternates_above_and_below_inside_the_band(paper_instances):
    """Band 30-120 m around 60 m, 14 m apart: 0, +1, -1, +2, -2, then only upwards.

    14 m is the instance's default spacing: 10 m safety distance plus twice the 2 m error.
    """
    instance = paper_instances["exp3-after"]
    assert instance.altitude.layer_spacing == 14.0
    assert layer_sequence(instance, 1) == [0]
    assert layer_sequence(instance, 5) == [0, 1, -1, 2, -2]
    assert layer_sequence(instance, 7) == [0, 1, -1, 2, -2, 3, 4]


def test_layer_sequence_refuses_a_band_without_room(paper_instances):
    """Eight 14 m layers do not fit in 30-120 m: InputError on ``altitude`` saying 7 fit."""
    instance = paper_instances["exp3-after"]
    with pytest.raises(InputError) as caught:
        layer_sequence(instance, 8)
    assert caught.value.path == "altitude"
    assert caught.value.source == instance.source
    message = str(caught.value)
    assert "30-120 m holds 7 layers" in message and "needs 8" in message
    assert "\n" not in message


@settings(max_examples=100, deadline=None)
@given(
    below=st.integers(0, 6),
    above=st.integers(0, 6),
    spacing=st.integers(5, 20),
    slack=st.integers(0, 4),
    count=st.integers(1, 16),
)
def test_layer_sequence_fills_any_band_in_order(
    paper_instances, below, above, spacing, slack, count
):
    """Any band: distinct layers inside it, by increasing |j| with +j first, or a clear error.

    The band holds ``below`` layers under the operating altitude and ``above`` over it (plus
    up to ``slack`` m that fits no further layer); ``1 + below + above`` is its capacity.
    """
    operating = 60.0 + below * spacing
    floor = operating - below * spacing - slack
    ceiling = operating + above * spacing + slack
    instance = with_band(paper_instances["exp3-after"], operating, float(spacing), floor, ceiling)
    capacity = 1 + below + above
    if count > capacity:
        with pytest.raises(InputError, match=f"holds {capacity} layers"):
            layer_sequence(instance, count)
        return
    layers = layer_sequence(instance, count)
    assert len(layers) == count == len(set(layers)) and layers[0] == 0
    assert all(-below <= j <= above for j in layers)
    keys = [(abs(j), -j) for j in layers]  # by |j|, +j before -j
    assert keys == sorted(keys)
    every = sorted(range(-below, above + 1), key=lambda j: (abs(j), -j))
    assert layers == every[:count]


def test_a_band_too_small_for_the_colours_is_refused_by_plan_migration(exp3_configurations):
    """exp3 needs two layers; a band that is only the operating altitude holds one: InputError."""
    instance, old, new = exp3_configurations
    flat = with_band(instance, 60.0, 14.0, 60.0, 60.0)
    with pytest.raises(InputError, match=r"holds 1 layers .* needs 2"):
        plan_migration(flat, old, new)


def test_layer_spacing_below_the_safety_distance_plus_the_margin_is_refused(exp3_configurations):
    """Layers 13 m apart, 10 m safety and 2 m altitude error (14 m needed): InputError.

    Exactly 14 m is enough; with no altitude error, 10 m is.
    """
    instance, old, new = exp3_configurations
    tight = with_band(instance, spacing=13.0)
    with pytest.raises(InputError) as caught:
        plan_migration(tight, old, new)
    assert caught.value.path == "altitude.layer_spacing_m"
    message = str(caught.value)
    assert "twice altitude.error_m (14 m)" in message and "got 13" in message
    exactly = plan_migration(with_band(instance, spacing=14.0), old, new)  # equal is enough
    assert exactly.safety.safe and exactly.safety.altitude_error == 2.0
    exact = plan_migration(with_band(instance, spacing=10.0, error=0.0), old, new)
    assert exact.safety.safe and exact.safety.min_separation == pytest.approx(10.0)


def _assert_launched_from_slots(plan, instance, depot):
    """Every vehicle starts on the ground: the GS at the origin, the others at distinct slots."""
    legs = plan.legs
    assert all(leg.move.start_on_ground and leg.trajectory[0][3] == 0.0 for leg in legs)
    (gs,) = [leg for leg in legs if leg.move.role == "gs"]
    assert gs.move.start == (0.0, 0.0)
    starts = [leg.move.start for leg in legs if leg.move.role != "gs"]
    assert len(set(starts)) == len(starts)
    hovering = [(0.0, 0.0), *(leg.move.end for leg in legs)]
    assert set(starts) == set(depot_slots(instance, depot, len(starts), hovering))


def test_exp3_from_the_ground_launches_everyone_safely(exp3_configurations):
    """old=None on exp3-after: the GS, the relay and both apps take off; the plan is safe."""
    instance, _, new = exp3_configurations
    plan = plan_migration(instance, None, new)
    assert len(plan.legs) == 4
    _assert_launched_from_slots(plan, instance, (0.0, 0.0))
    assert plan.safety.safe and independently_safe(plan, instance)
    assert_phases_respected(plan, instance)


@pytest.mark.parametrize("seed", range(4))
def test_random_deployments_from_the_ground_launch_from_distinct_slots(
    seed, wide_instance, random_migration
):
    """Random initial deployments (any depot): all launch at distinct slots, all plans safe."""
    rng = np.random.default_rng([99, seed])
    for _ in range(15):
        _, new, depot = random_migration(rng)
        plan = plan_migration(wide_instance, None, new, depot=depot)
        _assert_launched_from_slots(plan, wide_instance, depot)
        assert plan.parameters["depot"] == list(depot)
        assert plan.safety.safe and independently_safe(plan, wide_instance)
        assert_phases_respected(plan, wide_instance)


@pytest.mark.parametrize("seed", range(4))
def test_random_plans_keep_their_phases(seed, wide_instance, random_migration):
    """Random migrations: contiguous phases, makespan = last phase end, motions by phase."""
    rng = np.random.default_rng([11, seed])
    for _ in range(25):
        old, new, depot = random_migration(rng)
        assert_phases_respected(plan_migration(wide_instance, old, new, depot=depot), wide_instance)


@pytest.mark.parametrize("seed", range(4))
def test_conflicting_moves_fly_on_different_layers(seed, wide_instance, random_migration):
    """Dense random migrations: conflict-graph neighbours differ in layer, stayers use layer 0.

    Moves whose tracks pass within the safety distance of a staying UAV never use layer 0;
    UAVs that stay are on layer 0; different colours map to different layers.
    """
    safety = wide_instance.flight.safety_distance
    rng = np.random.default_rng([23, seed])
    conflicts_seen = near_seen = 0
    for _ in range(25):
        old, new, depot = random_migration(rng, extents=(60.0,))
        plan = plan_migration(wide_instance, old, new, depot=depot)
        layer = {leg.move.vehicle: leg.layer for leg in plan.legs}
        graph = conflict_graph([leg.move for leg in plan.legs], safety)
        for a, b in graph.edges:
            assert layer[graph.moves[a].vehicle] != layer[graph.moves[b].vehicle]
        for move, near in zip(graph.moves, graph.near_stay, strict=True):
            if near:
                assert layer[move.vehicle] != 0
        for leg in plan.legs:
            if leg.move.length <= 1e-9:
                assert leg.layer == 0
        colour_of = dict(zip([m.vehicle for m in graph.moves], plan.colouring.colour, strict=True))
        pairs = {(colour_of[v], layer[v]) for v in colour_of}
        assert len(pairs) == len({c for c, _ in pairs}) == len({j for _, j in pairs})
        conflicts_seen += len(graph.edges)
        near_seen += sum(graph.near_stay)
    assert conflicts_seen > 0 and near_seen > 0


def test_a_move_past_a_hovering_application_leaves_layer_0(paper_instances):
    """A relay passing 2 m from an application that stays put flies on another layer."""
    instance = paper_instances["exp3-after"]
    old = configuration([(-60.0, 52.0)], [("APP1", 0.0, 50.0)])
    new = configuration([(60.0, 52.0)], [("APP1", 0.0, 50.0)])
    plan = plan_migration(instance, old, new)
    (relay,) = [leg for leg in plan.legs if leg.move.role == "relay"]
    assert relay.layer != 0
    assert plan.safety.safe and independently_safe(plan, instance)


def test_a_move_clear_of_everyone_stays_on_layer_0(paper_instances):
    """A relay whose track stays 30 m from every other UAV keeps the operating altitude."""
    instance = paper_instances["exp3-after"]
    old = configuration([(-60.0, 30.0)], [("APP1", 0.0, 80.0)])
    new = configuration([(60.0, 30.0)], [("APP1", 0.0, 80.0)])
    plan = plan_migration(instance, old, new)
    assert plan.colouring.colours == 1 and plan.layers_used == [0]
    assert plan.safety.min_separation == pytest.approx(30.0)


def test_a_relay_beside_a_depot_slot_does_not_block_a_launch(paper_instances):
    """R1 hovers 1 m from where the first depot slot (20, 0) would be: the launch avoids it.

    Slots used to ignore the configurations, so the launch climbed at (20, 0) through 60 m
    while R1 stayed there, 1.00 m apart.
    """
    instance = paper_instances["exp3-after"]
    old = configuration([(21.0, 0.0)])
    new = configuration([(21.0, 0.0), (0.0, 100.0)])
    plan = plan_migration(instance, old, new)
    assert independently_safe(plan, instance)


def test_a_relay_beside_a_depot_slot_does_not_block_a_return(paper_instances):
    """The new relay position is 2 m from the first unobstructed slot: the return avoids it.

    Slots used to ignore the configurations, so R2 descended at (20, 0) past R1 settling at
    (22, 0, 60), 2.00 m apart.
    """
    instance = paper_instances["exp3-after"]
    old = configuration([(0.0, 100.0), (-100.0, 0.0)])
    new = configuration([(22.0, 0.0)])
    plan = plan_migration(instance, old, new)
    assert independently_safe(plan, instance)


def test_a_depot_whose_slot_is_under_the_gs_is_refused_or_planned_safely(paper_instances):
    """depot=(-20, 0): the first slot is the GS's take-off point; refuse it or avoid it."""
    instance = paper_instances["exp3-after"]
    old = configuration([(0.0, 100.0)])
    new = configuration([(0.0, 100.0), (100.0, 0.0)])
    try:
        plan = plan_migration(instance, old, new, depot=(-20.0, 0.0))
    except InputError as exc:
        assert "depot" in str(exc)
    else:
        assert independently_safe(plan, instance)
