"""Migrations between configurations that use different ground stations (issue 16).

On ``instances/multi-gs/two-clusters.json``: the fixed GS alone (27 relays, a 3 km chain) and
both GSs (no relay). Every plan is checked again here by the safety checker, with the
altitude error, on its own trajectories.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest

import skyhaul_opt as sk
from skyhaul_opt.configuration.model import NodePose
from skyhaul_opt.instance.geodesy import LocalFrame
from skyhaul_opt.migration.safety import check_separation
from skyhaul_opt.missions import MissionOptions, export_missions

ROOT = Path(__file__).resolve().parents[2]
TWO_CLUSTERS = ROOT / "instances" / "multi-gs" / "two-clusters.json"


@pytest.fixture(scope="module")
def clusters():
    """The instance, its one-GS configuration and its two-GS configuration."""
    instance = sk.read_instance(TWO_CLUSTERS)
    west = sk.solve(instance, "two-step-assign", gs_cost=1000.0).configuration
    both = sk.solve(instance, "two-step-assign").configuration
    assert west.relay_count == 27 and both.relay_count == 0
    return instance, west, both


def safe_again(plan, instance):
    """The plan's legs, re-checked with the instance's safety distance and altitude error."""
    trajectories = {leg.move.vehicle: leg.trajectory for leg in plan.legs}
    safety, error = instance.flight.safety_distance, instance.altitude.error
    return check_separation(trajectories, safety, altitude_error=error).safe


def gs_moves(plan):
    """The GS UAVs' moves by vehicle id."""
    return {leg.move.vehicle: leg.move for leg in plan.legs if leg.move.role == "gs"}


def test_a_newly_used_gs_launches_at_its_site_and_relays_land_at_the_nearer_depot(clusters):
    """One GS -> both: GS-EAST climbs at its site; each relay lands by the GS nearer to it."""
    instance, west, both = clusters
    plan = sk.plan_migration(instance, west, both)
    assert plan.safety.safe and safe_again(plan, instance)
    moves = gs_moves(plan)
    east = moves["GS-EAST"]
    assert east.start_on_ground and not east.end_on_ground
    assert east.start == east.end == (3000.0, 0.0)
    assert not moves["GS"].start_on_ground and moves["GS"].length == 0.0
    sites = {s.id: (s.x, s.y) for s in instance.sites}
    landings = [leg.move for leg in plan.legs if leg.move.role == "relay"]
    assert len(landings) == 27 and all(m.end_on_ground for m in landings)
    for move in landings:
        nearest = min(sites.values(), key=lambda p: math.dist(p, move.start))
        assert math.dist(move.end, nearest) < 100.0, (move.vehicle, move.start, move.end)
    assert plan.parameters["depot"] is None  # the depots of the GSs in use


def test_a_gs_no_longer_used_lands_and_launches_come_from_the_better_depot(clusters):
    """Both -> one GS: GS-EAST lands at its site; launches from the better depot.

    The 27 launches' bottleneck is no worse than with every relay launched from the origin.
    """
    instance, west, both = clusters
    plan = sk.plan_migration(instance, both, west)
    assert plan.safety.safe and safe_again(plan, instance)
    east = gs_moves(plan)["GS-EAST"]
    assert east.end_on_ground and not east.start_on_ground and east.to_id is None
    origin_only = sk.plan_migration(instance, both, west, depot=(0.0, 0.0))
    assert plan.moves.matching.bottleneck <= origin_only.moves.matching.bottleneck + 1e-9


def test_every_gs_uav_gets_a_mission_with_its_own_home(clusters, tmp_path):
    """The export of one GS -> both writes a file per GS UAV; GS-EAST's home is its site."""
    instance, west, both = clusters
    path = tmp_path / "plan.json"
    sk.write_plan(sk.plan_migration(instance, west, both), path)
    export = export_missions(instance, sk.read_plan(path), "plan", MissionOptions("px4"))
    assert {"GS.plan", "GS-EAST.plan"} <= set(export.files)
    roles = [v for v in export.manifest["vehicles"] if v["role"] == "gs"]
    assert [v["id"] for v in roles] == ["GS", "GS-EAST"]
    frame = sk.read_instance(TWO_CLUSTERS).origin
    (east,) = [m for m in export.missions if m.vehicle == "GS-EAST"]
    x, y = LocalFrame(frame).to_local(east.home.lat, east.home.lon)
    assert math.dist((float(x), float(y)), (3000.0, 0.0)) < 0.01


def test_a_relay_ending_over_a_landing_gs_flies_above_its_column(clusters):
    """A relay moved onto GS-EAST's site while GS-EAST lands: it gets a layer above the others.

    GS-EAST descends its column in phase 3 while the relay changes altitude at its target;
    on a layer at or below the operating altitude they would meet. The plan lifts the relay
    to a layer of its own above every layer in use, and stays safe both ways.
    """
    instance, west, both = clusters
    relays = list(west.relays)
    k = min(range(len(relays)), key=lambda j: math.dist((relays[j].x, relays[j].y), (3000, 0)))
    relays[k] = NodePose(relays[k].id, 3000.0, 3.0, relays[k].yaw)
    over = dataclasses.replace(west, relays=tuple(relays))
    plan = sk.plan_migration(instance, both, over)
    assert plan.safety.safe and safe_again(plan, instance)
    layers = {leg.move.to_id: leg.layer for leg in plan.legs if leg.move.role == "relay"}
    assert layers[relays[k].id] == max(layers.values()) > 0
    back = sk.plan_migration(instance, over, both)
    assert back.safety.safe and safe_again(back, instance)


def test_applications_launch_from_the_depot_of_their_nearest_gs(clusters):
    """From the ground to both GSs: A1 and A2 take off by GS, B1 and B2 by GS-EAST."""
    instance, _, both = clusters
    plan = sk.plan_migration(instance, None, both)
    assert plan.safety.safe and safe_again(plan, instance)
    starts = {leg.move.vehicle: leg.move.start for leg in plan.legs}
    for app, site in (("A1", (0, 0)), ("A2", (0, 0)), ("B1", (3000, 0)), ("B2", (3000, 0))):
        assert math.dist(starts[app], site) < 50.0, (app, starts[app])
