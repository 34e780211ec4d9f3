"""The verifier on exact edges: sector ties and links at the connectivity threshold (issue 10.8).

The verifier judges with the one documented rule (skyhaul_opt.geometry: ties go to the lower
radio) and no margin: a link exists exactly when its raw capacity reaches the threshold.
"""

from __future__ import annotations

import math

import pytest

from skyhaul_opt.configuration.model import Configuration, NodePose
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.verifier import verify

RADIUS_M = 80.0
DEMAND = 300.0


def _tie_instance():
    """A 3-radio GS with two applications 80 m away at bearings 120 and 0 deg."""
    apps = [
        {
            "id": f"A{k}",
            "x": RADIUS_M * math.cos(t),
            "y": RADIUS_M * math.sin(t),
            "demand_mbps": DEMAND,
        }
        for k, t in ((1, math.radians(120.0)), (2, 0.0))
    ]
    return instance_from_document(
        {
            "name": "tie",
            "radio_profile": "wap60g-paper",
            "ground_station": {"radios": 3},
            "relays": {"radios": 3},
            "applications": apps,
        }
    )


def _direct(instance, gs_yaw: float) -> Configuration:
    apps = [NodePose(a.id, a.x, a.y, math.atan2(-a.y, -a.x)) for a in instance.applications]
    return Configuration.with_paths(
        NodePose("GS", 0.0, 0.0, gs_yaw), [], apps, {a.id: (a.id, "GS") for a in apps}
    )


@pytest.mark.parametrize("yaw_deg", [60.0, 780.0, 60.0 + 1e-9, 60.0 - 1e-9, -300.0])
def test_two_neighbours_on_the_boundaries_share_the_lower_radio(yaw_deg):
    """Two applications exactly on the +-60 deg boundaries of radio 0 share radio 0.

    GS yaw 60 deg puts both 60 deg off radio 0 (on its boundaries with radios 1 and 2): by the
    tie rule both are on radio 0 and share its time, lambda
    = 1 / (2 T / C(80 m, 60 deg)) = 0.646, whatever the representation of the yaw (780 deg,
    -300 deg) or a change within the tie tolerance (1e-9 deg). Before the rule, 780 deg and
    60 + 1e-9 deg put the second one on radio 2 and reported lambda = 1.
    """
    instance = _tie_instance()
    report = verify(instance, _direct(instance, math.radians(yaw_deg)), target=0.0)
    assert [link.radio_v for link in report.links] == [0, 0]
    capacity = float(instance.profile.capacity(RADIUS_M, math.pi / 3, 0.0))
    assert report.lam == pytest.approx(capacity / (2 * DEMAND), abs=1e-9)
    assert report.lam < 0.7


def test_a_clear_yaw_change_moves_one_neighbour_to_its_own_radio():
    """1e-6 deg past the tie the second application is clearly nearer radio 2: lambda = 1."""
    instance = _tie_instance()
    report = verify(instance, _direct(instance, math.radians(60.0 + 1e-6)), target=1.0)
    assert [link.radio_v for link in report.links] == [0, 2]
    assert report.feasible and report.lam == 1.0


def _edge_distance(profile, below: bool) -> float:
    """A distance whose aligned raw capacity is just below (or at/above) the threshold."""
    dist = float(profile.max_range(profile.threshold))
    step = math.inf if below else -math.inf
    for _ in range(200):
        raw = float(profile.raw(dist, 0.0, 0.0))
        if (raw < profile.threshold) == below:
            return dist
        dist = math.nextafter(dist, step)
    raise AssertionError("no edge distance found")


@pytest.mark.parametrize("below", [True, False])
def test_a_link_exists_exactly_when_its_raw_capacity_reaches_the_threshold(below):
    """No tolerance at the threshold: raw 100 - 1e-13 Mbps is no link, raw >= 100 is one.

    The verifier is exact here; it is the solvers that keep a margin above the threshold
    (skyhaul_opt.margins), so that they never report such a link.
    """
    doc = {
        "name": "edge",
        "radio_profile": "wap60g-paper",
        "ground_station": {"radios": "unlimited"},
        "relays": {"radios": 3},
        "applications": [{"id": "A1", "x": 100.0, "y": 0.0, "demand_mbps": 50.0}],
    }
    probe = instance_from_document(doc)
    dist = _edge_distance(probe.profile, below)
    doc["applications"][0]["x"] = dist
    instance = instance_from_document(doc)
    raw = float(instance.profile.raw(dist, 0.0, 0.0))
    assert abs(raw - instance.profile.threshold) < 1e-9
    configuration = Configuration.with_paths(
        NodePose("GS", 0.0, 0.0, 0.0),
        [],
        [NodePose("A1", dist, 0.0, math.pi)],
        {"A1": ("A1", "GS")},
    )
    report = verify(instance, configuration, target=0.0)
    assert report.feasible is (not below)
    if below:
        assert any(r.startswith("link A1-GS:") for r in report.reasons)
