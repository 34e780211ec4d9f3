"""The verifier on several ground stations: any used GS is a sink, uplinks are shared resources.

The configurations are hand-made on ``instances/multi-gs/two-clusters.json`` (a fixed GS at
the origin, a candidate GS-EAST with a 1 Gbps uplink 3 km east, two 300 Mbps applications
beside each) and on a two-GS form of exp1-near.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from skyhaul_opt.configuration.files import read_solution, write_solution
from skyhaul_opt.configuration.model import Configuration, NodePose, PathShare, Solution
from skyhaul_opt.instance import read_instance
from skyhaul_opt.instance.build import instance_from_document
from skyhaul_opt.verifier import verify

ROOT = Path(__file__).resolve().parents[2]
TWO_CLUSTERS = ROOT / "instances" / "multi-gs" / "two-clusters.json"
BOTH_GS = ROOT / "tests" / "data" / "multi_gs" / "two-clusters-both-gs.json"


@pytest.fixture(scope="module")
def clusters():
    """The instance and its hand-made configuration: each cluster to its own GS, direct."""
    return read_instance(TWO_CLUSTERS), read_solution(BOTH_GS).configuration


def with_uplink(instance, gs, uplink):
    """The instance with another uplink capacity at site ``gs``."""
    sites = tuple(
        dataclasses.replace(s, uplink=uplink) if s.id == gs else s for s in instance.sites
    )
    return dataclasses.replace(instance, ground_stations=sites)


def test_each_cluster_to_its_own_gs_is_feasible_and_names_the_gs(clusters):
    """Both GSs used, no relay: feasible at lambda 1; each session names its GS."""
    instance, configuration = clusters
    report = verify(instance, configuration)
    assert report.feasible and report.lam == 1.0 and report.relay_count == 0
    assert {s.id: s.ground_stations for s in report.sessions} == {
        "A1": ("GS",),
        "A2": ("GS",),
        "B1": ("GS-EAST",),
        "B2": ("GS-EAST",),
    }
    (uplink,) = report.uplinks
    assert (uplink.ground_station, uplink.carried, uplink.capacity) == ("GS-EAST", 600.0, 1000.0)
    assert uplink.utilization == pytest.approx(0.6) and not uplink.overloaded
    metrics = report.metrics()
    assert metrics["ground_stations"]["B2"] == ["GS-EAST"]
    assert metrics["uplink_utilization"] == {"GS-EAST": pytest.approx(0.6)}


def test_an_uplink_bounds_lambda_like_a_radio(clusters):
    """A 400 Mbps uplink for 600 Mbps: lambda 2/3, a reason naming the uplink, fair shares."""
    instance, configuration = clusters
    report = verify(with_uplink(instance, "GS-EAST", 400.0), configuration)
    assert not report.feasible and report.lam == pytest.approx(400.0 / 600.0)
    assert any(
        "GS-EAST's uplink is overloaded: 600.0 Mbps on 400 Mbps" in r for r in report.reasons
    )
    throughput = report.throughputs()
    assert throughput["B1"] + throughput["B2"] == pytest.approx(400.0)
    assert throughput["A1"] == pytest.approx(300.0)  # the other GS is not held back
    assert verify(with_uplink(instance, "GS-EAST", 400.0), configuration, target=0.6).feasible


def test_a_fixed_site_left_out_and_a_gs_off_its_site_are_refused(clusters):
    """Fixed GS missing; a GS 50 m from its site; a GS that is no site: one reason each."""
    instance, configuration = clusters
    east = configuration.other_ground_stations[0]
    alone = dataclasses.replace(configuration, ground_station=east, other_ground_stations=())
    reasons = verify(instance, alone).reasons
    assert "fixed ground station GS is not in the configuration" in reasons
    moved = dataclasses.replace(
        configuration, other_ground_stations=(NodePose("GS-EAST", 3050.0, 0.0, east.yaw),)
    )
    assert any(
        "GS-EAST is at (3050.000, 0.000), but its site is at" in r
        for r in verify(instance, moved).reasons
    )
    stranger = dataclasses.replace(
        configuration, other_ground_stations=(east, NodePose("GS-WEST", -3000.0, 0.0))
    )
    assert (
        "ground station GS-WEST is not a site of the instance" in verify(instance, stranger).reasons
    )


def test_a_route_must_end_at_a_gs_the_configuration_uses(clusters):
    """B2 routed to B1 ends at no GS; without GS-EAST deployed, routes to it use a missing node."""
    instance, configuration = clusters
    routes = dict(configuration.routes) | {"B2": (PathShare(("B2", "B1")),)}
    report = verify(instance, dataclasses.replace(configuration, routes=routes))
    assert report.lam == 0.0
    assert any("B2-B1: does not end at a ground station" in r for r in report.reasons)
    only_gs = dataclasses.replace(configuration, other_ground_stations=())
    report = verify(instance, only_gs)
    assert any("uses GS-EAST, which is not deployed" in r for r in report.reasons)


def test_a_session_may_split_over_two_ground_stations(base_document):
    """exp1-near with a second GS 30 m east of the first: APP1 split 50/50 over both.

    APP1's one radio points down its column; both GSs are within 12 deg of its boresight.
    """
    document = dict(base_document)
    layout = document.pop("ground_station")
    document["ground_stations"] = [
        {"id": "GS", "x": 0, "y": 0, **layout, "fixed": True},
        {"id": "GS2", "x": 30, "y": 0, "radios": 2, "uplink_mbps": 200},
    ]
    instance = instance_from_document(document)
    app1, app2 = instance.applications
    up = math.pi / 2
    to_app1 = math.atan2(app1.y, app1.x - 30.0)
    configuration = Configuration(
        NodePose("GS", 0.0, 0.0, up),
        (),
        (
            NodePose("APP1", app1.x, app1.y, -up),
            NodePose("APP2", app2.x, app2.y, math.atan2(-app2.y, -app2.x)),
        ),
        {
            "APP1": (PathShare(("APP1", "GS"), 0.5), PathShare(("APP1", "GS2"), 0.5)),
            "APP2": (PathShare(("APP2", "GS"), 1.0),),
        },
        (NodePose("GS2", 30.0, 0.0, to_app1),),
    )
    report = verify(instance, configuration, target=0.0)
    assert report.reasons == []
    app1_report = next(s for s in report.sessions if s.id == "APP1")
    assert app1_report.ground_stations == ("GS", "GS2") and app1_report.valid
    (uplink,) = report.uplinks
    assert uplink.carried == pytest.approx(225.0)  # half of APP1's 450 Mbps
    assert report.lam <= 200.0 / 225.0 + 1e-9  # the 200 Mbps uplink binds at most this


def test_a_single_gs_instance_takes_no_second_gs(paper_instances):
    """On exp1-near, a configuration with an extra GS is refused by name."""
    instance = paper_instances["exp1-near"]
    app1, app2 = instance.applications
    configuration = Configuration(
        NodePose("GS", 0.0, 0.0, 0.0),
        (),
        (NodePose("APP1", app1.x, app1.y), NodePose("APP2", app2.x, app2.y)),
        {"APP1": (PathShare(("APP1", "GS")),), "APP2": (PathShare(("APP2", "GS")),)},
        (NodePose("GS2", 500.0, 0.0),),
    )
    reasons = verify(instance, configuration).reasons
    assert "ground station GS2: the instance has one ground station" in reasons


def test_multi_gs_configurations_survive_a_file_round_trip(clusters, tmp_path):
    """write_solution writes ``ground_stations``; read_solution gives the same configuration."""
    instance, configuration = clusters
    path = tmp_path / "s.json"
    write_solution(Solution(instance.name, configuration), path)
    assert '"ground_stations"' in path.read_text() and '"ground_station"' not in path.read_text()
    assert read_solution(path).configuration == configuration


@settings(max_examples=25, deadline=None)
@given(names=st.permutations(["GS", "GS-EAST", "Z9", "east_2"]), reverse=st.booleans())
def test_relabelling_and_reordering_the_sites_changes_no_verdict(clusters, names, reverse):
    """Renaming both GS sites (consistently) and reversing their order keeps every number."""
    instance, configuration = clusters
    rename = {"GS": names[0], "GS-EAST": names[1]}
    sites = [dataclasses.replace(s, id=rename[s.id]) for s in instance.sites]
    relabelled = dataclasses.replace(
        instance, ground_stations=tuple(reversed(sites) if reverse else sites)
    )
    stations = [dataclasses.replace(g, id=rename[g.id]) for g in configuration.ground_stations]
    if reverse:
        stations.reverse()
    routes = {
        sid: tuple(
            PathShare(tuple(rename.get(n, n) for n in share.path), share.fraction)
            for share in shares
        )
        for sid, shares in configuration.routes.items()
    }
    moved = Configuration(stations[0], (), configuration.applications, routes, tuple(stations[1:]))
    before, after = verify(instance, configuration), verify(relabelled, moved)
    assert after.feasible == before.feasible and after.lam == pytest.approx(before.lam)
    assert after.throughputs() == pytest.approx(before.throughputs())
    assert [u.utilization for u in after.uplinks] == pytest.approx(
        [u.utilization for u in before.uplinks]
    )


def test_a_relay_may_not_take_the_id_of_a_site(clusters):
    """A relay named like the unused candidate GS-EAST is refused, never given its radios."""
    instance, configuration = clusters
    west_only = dataclasses.replace(
        configuration,
        other_ground_stations=(),
        relays=(NodePose("GS-EAST", 1500.0, 0.0),),
    )
    reasons = verify(instance, west_only).reasons
    assert "GS-EAST is the id of a ground-station site, not of a relay" in reasons
