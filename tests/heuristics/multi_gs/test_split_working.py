"""SplitWorking: shares of split sessions as paths of their own, merged back on the way out."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import skyhaul_opt as sk
from skyhaul_opt.configuration.model import Configuration, NodePose, PathShare
from skyhaul_opt.geometry import serving_radio
from skyhaul_opt.heuristics.multi_gs.split_working import SplitWorking

TWIN = Path(__file__).resolve().parents[3] / "instances" / "multi-gs" / "twin-uplinks.json"


@pytest.fixture(scope="module")
def instance():
    """The twin-uplinks instance (GS and GS-B 80 m apart)."""
    return sk.read_instance(TWIN)


def fanning(instance) -> Configuration:
    """A1 split over two first hops (R1 toward GS, R2 toward GS-B); A2 straight to GS-B."""
    a1, a2 = instance.application_index["A1"], instance.application_index["A2"]
    return Configuration(
        NodePose("GS", 0.0, 0.0, 0.0),
        (NodePose("R1", -40.0, 210.0, 0.0), NodePose("R2", 60.0, 200.0, 0.0)),
        (NodePose("A1", a1.x, a1.y, 0.0), NodePose("A2", a2.x, a2.y, 0.0)),
        {
            "A1": (PathShare(("A1", "R1", "GS"), 0.5), PathShare(("A1", "R2", "GS-B"), 0.5)),
            "A2": (PathShare(("A2", "R2", "GS-B"), 0.5), PathShare(("A2", "R2", "GS-B"), 0.5)),
        },
        (NodePose("GS-B", 80.0, 0.0, 0.0),),
    )


def test_each_share_is_a_path_carrying_its_fraction_of_the_demand(instance):
    """Four shares, each with half its session's demand; the GS nodes have their sites' radios."""
    working = SplitWorking(instance, fanning(instance))
    assert sorted(working.routes) == ["A1@0", "A1@1", "A2@0", "A2@1"]
    assert working.demand["A1@1"] == pytest.approx(150.0)
    assert working.neighbours("R2") == {"A1": 150.0, "A2": 300.0, "GS-B": 450.0}
    assert working.layout("GS-B") is instance.site_index["GS-B"].radios


def test_equal_shares_merge_into_one_path_and_the_used_gss_are_kept(instance):
    """A2's two identical shares become one path with fraction 1; both GSs stay."""
    out = SplitWorking(instance, fanning(instance)).configuration()
    assert out.routes["A2"] == (PathShare(("A2", "R2", "GS-B"), 1.0),)
    assert [s.fraction for s in out.routes["A1"]] == [0.5, 0.5]
    assert [g.id for g in out.ground_stations] == ["GS", "GS-B"]


def test_an_application_with_two_first_hops_is_aimed_between_them(instance):
    """Solve_Orient aims A1 between its two first hops.

    Both are off boresight by less than the angle between them, which aiming at either one
    would leave the other off.
    """
    working = SplitWorking(instance, fanning(instance))
    working.aim_applications()
    spread = []
    for hop in ("R1", "R2"):
        delta = working.position[hop] - working.position["A1"]
        bearing = math.atan2(delta[1], delta[0])
        _, alpha = serving_radio(bearing, working.yaw["A1"], np.array([0.0]))
        spread.append(abs(float(alpha)))
        assert working.end_angle("A1", hop) == pytest.approx(float(alpha))
    r1, r2 = (working.position[h] - working.position["A1"] for h in ("R1", "R2"))
    between = abs(math.atan2(r1[1], r1[0]) - math.atan2(r2[1], r2[0]))
    assert max(spread) < between
