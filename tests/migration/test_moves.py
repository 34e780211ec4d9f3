"""Who flies where: depot slots, launches and returns, applications and the GS."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from skyhaul_opt.configuration.model import Configuration, NodePose, default_ground_station
from skyhaul_opt.errors import InputError
from skyhaul_opt.migration.moves import depot_slots, plan_moves


def configuration(relays, apps=()):
    """A configuration with relays ``R1..`` and applications given as ``(id, x, y)``."""
    return Configuration(
        default_ground_station(),
        tuple(NodePose(f"R{k + 1}", x, y) for k, (x, y) in enumerate(relays)),
        tuple(NodePose(a, x, y) for a, x, y in apps),
        {},
    )


def brute_force_bottleneck(sources, targets):
    """The least longest flight over every assignment of sources to targets."""
    return min(
        max(math.dist(sources[i], targets[j]) for i, j in enumerate(order))
        for order in itertools.permutations(range(len(targets)))
    )


def occupied(old, new):
    """Where UAVs hover in a migration: the GS and every node of both configurations."""
    points = [(0.0, 0.0)]
    for configuration_ in (old, new):
        if configuration_ is not None:
            points += [(n.x, n.y) for n in (*configuration_.relays, *configuration_.applications)]
    return points


@pytest.mark.parametrize("depot", [(0.0, 0.0), (-40.0, 25.0)])
def test_depot_slots_keep_clear_of_each_other_and_the_depot(paper_instances, depot):
    """Unobstructed, the first slot is two safety distances east; slots are 1.5 apart."""
    instance = paper_instances["exp3-after"]
    safety = instance.flight.safety_distance
    slots = depot_slots(instance, depot, 12)
    assert len(slots) == 12
    assert slots[0] == pytest.approx((depot[0] + 2 * safety, depot[1]))
    assert min(math.dist(s, depot) for s in slots) == pytest.approx(2 * safety)
    gaps = [math.dist(a, b) for a, b in itertools.combinations(slots, 2)]
    assert min(gaps) >= 1.5 * safety - 1e-9
    assert depot_slots(instance, depot, 0) == []


def test_depot_slots_avoid_every_hovering_position(paper_instances):
    """A crowd of UAVs around the depot: no slot within 1.5 safety distances of any of them."""
    instance = paper_instances["exp3-after"]
    safety = instance.flight.safety_distance
    crowd = [(x, y) for x in range(-60, 61, 10) for y in range(-60, 61, 10) if (x, y) != (0, 0)]
    slots = depot_slots(instance, (0.0, 0.0), 5, crowd)
    assert len(slots) == 5
    for slot in slots:
        assert min(math.dist(slot, p) for p in crowd) >= 1.5 * safety - 1e-9


def test_extra_new_relays_launch_from_distinct_slots(paper_instances):
    """Two relays more: two launches ``new-<id>`` from two slots, bottleneck-optimal matching.

    The bottleneck over relays and slots is checked by brute force.
    """
    instance = paper_instances["exp3-after"]
    old = configuration([(0, 100), (100, 0)])
    new = configuration([(0, 120), (90, 10), (-50, -50), (60, 60)])
    plan = plan_moves(instance, old, new)
    relays = plan.relay_moves
    launches = [m for m in relays if m.start_on_ground]
    assert len(relays) == 4 and len(launches) == 2
    slots = depot_slots(instance, (0.0, 0.0), 2, occupied(old, new))
    assert {m.start for m in launches} == set(slots)
    assert all(m.vehicle == f"new-{m.to_id}" and m.from_id is None for m in launches)
    assert sorted(m.to_id for m in relays) == ["R1", "R2", "R3", "R4"]
    assert not any(m.end_on_ground for m in relays)
    sources = [(0, 100), (100, 0), *slots]
    targets = [(r.x, r.y) for r in new.relays]
    expected = brute_force_bottleneck(sources, targets)
    assert plan.matching.bottleneck == pytest.approx(expected)
    assert max(m.length for m in relays) == pytest.approx(expected)


def test_surplus_old_relays_return_to_distinct_slots(paper_instances):
    """Two relays fewer: two relays land (``end_on_ground``) at two distinct slots."""
    instance = paper_instances["exp3-after"]
    old = configuration([(0, 100), (100, 0), (-60, 30), (40, -80)])
    new = configuration([(0, 110), (95, 5)])
    relays = plan_moves(instance, old, new).relay_moves
    returns = [m for m in relays if m.end_on_ground]
    assert len(relays) == 4 and len(returns) == 2
    assert {m.end for m in returns} == set(depot_slots(instance, (0.0, 0.0), 2, occupied(old, new)))
    assert all(m.to_id is None and m.vehicle == m.from_id for m in returns)
    assert sorted(m.vehicle for m in relays) == ["R1", "R2", "R3", "R4"]


def test_applications_keep_their_identity_and_the_gs_stays(paper_instances):
    """Each application flies from its old to its new position; the GS's move has no length."""
    instance = paper_instances["exp3-after"]
    old = configuration([(0, 50)], [("APP1", 0, 100), ("APP2", 0, -100)])
    new = configuration([(0, -50)], [("APP1", 0, -100), ("APP2", 0, 100)])
    plan = plan_moves(instance, old, new)
    apps = {m.vehicle: m for m in plan.moves if m.role == "application"}
    assert apps["APP1"].start == (0.0, 100.0) and apps["APP1"].end == (0.0, -100.0)
    assert apps["APP2"].start == (0.0, -100.0) and apps["APP2"].end == (0.0, 100.0)
    (gs,) = [m for m in plan.moves if m.role == "gs"]
    assert gs.length == 0 and not gs.moves


def test_from_the_ground_everyone_launches_and_apps_take_the_later_slots(paper_instances):
    """old=None: relays launch from the first slots, applications next, the GS at the origin."""
    instance = paper_instances["exp3-after"]
    new = configuration([(0, -180)], [("APP1", 0, 100), ("APP2", 0, -360)])
    plan = plan_moves(instance, None, new)
    assert all(m.start_on_ground for m in plan.moves)
    slots = depot_slots(instance, (0.0, 0.0), 3, occupied(None, new))
    assert plan.relay_moves[0].start == slots[0]
    assert [m.start for m in plan.moves if m.role == "application"] == slots[1:]
    assert [m.start for m in plan.moves if m.role == "gs"] == [(0.0, 0.0)]


def test_configurations_with_different_applications_are_refused(paper_instances):
    """APP2 in one configuration and APP3 in the other: InputError naming both."""
    instance = paper_instances["exp3-after"]
    old = configuration([], [("APP1", 0, 100), ("APP2", 0, -100)])
    new = configuration([], [("APP1", 0, 100), ("APP3", 0, -100)])
    with pytest.raises(InputError, match=r"APP2.*APP3") as caught:
        plan_moves(instance, old, new)
    assert caught.value.path == "applications"


def test_both_matching_methods_give_the_same_bottleneck_and_total(paper_instances):
    """plan_moves(method="paper") and the default reach the same bottleneck and total."""
    instance = paper_instances["exp3-after"]
    rng = np.random.default_rng(5)
    old = configuration(rng.integers(-10, 10, (6, 2)) * 15.0)
    new = configuration(rng.integers(-10, 10, (8, 2)) * 15.0)
    paper, threshold = (
        plan_moves(instance, old, new, method="paper"),
        plan_moves(instance, old, new),
    )
    assert paper.method == "paper" and threshold.method == "threshold"
    assert paper.matching.bottleneck == pytest.approx(threshold.matching.bottleneck)
    assert paper.matching.total == pytest.approx(threshold.matching.total)


def test_a_launched_relay_is_never_named_like_an_application(paper_instances):
    """An application called ``new-R1`` keeps its name; the relay launched for R1 gets another.

    Launched relays are named ``new-<id>``; before, an application with that very name made
    two vehicles of one id (and so one mission file for both).
    """
    instance = paper_instances["exp3-after"]
    old = configuration([], apps=[("new-R1", 0.0, 360.0), ("APP2", 0.0, -100.0)])
    new = configuration([(0.0, 180.0)], apps=[("new-R1", 0.0, 360.0), ("APP2", 0.0, -100.0)])
    vehicles = [m.vehicle for m in plan_moves(instance, old, new).moves]
    assert len(vehicles) == len(set(vehicles))
    assert "new-new-R1" in vehicles and vehicles.count("new-R1") == 1


def test_kept_relays_stay_matched_to_themselves(paper_instances):
    """``keep``: R1 stays although M2BM alone would swap it for a shorter bottleneck.

    R1 stands halfway between old R2 and new R3: without ``keep``, M2BM sends R1 to R3's place
    and R2 to R1's (two 200 m flights instead of one of 400 m). With ``keep={"R1"}`` only R2 is
    matched (to R3); a kept relay that is not at one place in both is refused.
    """
    instance = paper_instances["exp3-after"]
    old = configuration([(0, 300), (-200, 300)])
    new = Configuration(
        default_ground_station(),
        (NodePose("R1", 0, 300), NodePose("R3", 200, 300)),
        (),
        {},
    )
    free = {m.from_id: m.to_id for m in plan_moves(instance, old, new).relay_moves}
    assert free["R1"] == "R3"  # the premise: M2BM alone swaps
    kept = plan_moves(instance, old, new, keep=frozenset({"R1"})).relay_moves
    assert {(m.from_id, m.to_id) for m in kept} == {("R1", "R1"), ("R2", "R3")}
    assert next(m for m in kept if m.from_id == "R1").length == 0.0
    with pytest.raises(InputError, match="relay R2 is not at one place"):
        plan_moves(instance, old, new, keep=frozenset({"R2"}))
