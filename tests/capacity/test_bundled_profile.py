"""The bundled profile: lookup by name, and DESIGN §2's single-relay fact for exp1 at 360 m."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize

from skyhaul_opt.capacity import bundled_profile_names, load_bundled_profile
from skyhaul_opt.configuration import Configuration, NodePose
from skyhaul_opt.errors import InputError
from skyhaul_opt.heuristics import solve_orient
from skyhaul_opt.verifier import verify


def test_bundled_profiles_are_listed_and_unknown_names_rejected():
    """wap60g-paper is bundled; an unknown name lists the known ones."""
    assert "wap60g-paper" in bundled_profile_names()
    with pytest.raises(InputError, match=r"known: .*wap60g-paper"):
        load_bundled_profile("no-such-radio")


def _single_relay_lambda(instance, xy) -> float:
    """lambda of the best yaw for a relay at xy serving both apps (GS and apps aimed at it)."""
    neighbours = np.vstack([[0.0, 0.0], instance.app_positions])
    loads = np.array([900.0, 450.0, 450.0])
    orientation = solve_orient(
        xy, instance.relay_radios, neighbours, np.zeros(3), loads, instance.profile
    )
    return min(orientation.lam, 1.0)


def test_best_single_relay_for_exp1_far_reaches_about_0_79(paper_instances):
    """DESIGN §2 fact 5: one relay restores lambda ~ 0.79 at 360 m; lambda = 1 needs more.

    The relay position is searched on a 5 m grid and refined; its yaw is exact (Solve_Orient);
    the GS and the apps aim at the relay. The verifier then scores the configuration.
    """
    instance = paper_instances["exp1-far"]
    xs, ys = np.meshgrid(np.arange(-60, 121, 5.0), np.arange(60, 361, 5.0))
    scores = [
        _single_relay_lambda(instance, (x, y)) for x, y in zip(xs.ravel(), ys.ravel(), strict=True)
    ]
    start = np.array([xs.ravel()[np.argmax(scores)], ys.ravel()[np.argmax(scores)]])
    best = minimize(
        lambda p: -_single_relay_lambda(instance, p),
        start,
        method="Nelder-Mead",
        options={"xatol": 1e-3, "fatol": 1e-9},
    )
    xy = best.x
    neighbours = np.vstack([[0.0, 0.0], instance.app_positions])
    orientation = solve_orient(
        xy, instance.relay_radios, neighbours, np.zeros(3), [900, 450, 450], instance.profile
    )
    relay = NodePose("R1", float(xy[0]), float(xy[1]), orientation.yaw)
    apps = [
        NodePose(a.id, a.x, a.y, math.atan2(xy[1] - a.y, xy[0] - a.x))
        for a in instance.applications
    ]
    configuration = Configuration.with_paths(
        NodePose("GS", 0.0, 0.0, math.atan2(xy[1], xy[0])),
        [relay],
        apps,
        {"APP1": ["APP1", "R1", "GS"], "APP2": ["APP2", "R1", "GS"]},
    )
    report = verify(instance, configuration, target=0.75)
    assert report.feasible, report.reasons
    assert report.lam == pytest.approx(0.79, abs=0.015)
    assert report.lam < 1.0
