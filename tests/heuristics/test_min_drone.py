"""MinDrone: the best GS yaw without relays, on the paper's field experiments."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skyhaul_opt.heuristics import orientation_lambda, solve_min_drone
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.verifier import verify


def test_min_drone_is_verifier_feasible_on_every_paper_instance(paper_instances):
    """No relays, direct routes, lambda > 0 and the verifier accepts it (target 0)."""
    for name, instance in paper_instances.items():
        configuration = solve_min_drone(instance).configuration
        report = verify(instance, configuration, target=0.0)
        assert report.feasible, (name, report.reasons)
        assert configuration.relay_count == 0 and report.lam > 0


def test_exp1_near_and_far_lambdas(paper_instances):
    """Both apps share one GS radio: 150 m gives 808.4 Mbps links, 360 m gives 100.7 Mbps.

    lambda = 1 / (450/C + 450/C) = C / 900 with C = Cap(D, 6 deg, 0).
    """
    for name, dist in (("exp1-near", 150.0), ("exp1-far", 360.0)):
        instance = paper_instances[name]
        report = verify(instance, solve_min_drone(instance).configuration, target=0.0)
        a, b, c, f = -1 / 176, -3 / 52, -45 / 572, 11100 / 11
        cap = f + a * dist**2 + b * 36 + c * 6 * dist
        assert report.lam == pytest.approx(cap / 900, rel=1e-9)
    # 0.898 at 150 m (the paper: ~800 Mbps aggregate) and 0.112 at 360 m


def test_gs_yaw_beats_a_dense_grid(base_document):
    """The exact yaw search is at least as good as a 0.005 deg grid (3 GS radios, 5 apps)."""
    base_document["ground_station"] = {"radios": 3}
    rng = np.random.default_rng(5)
    base_document["applications"] = [
        {
            "id": f"A{i}",
            "r": float(rng.uniform(60, 300)),
            "theta_deg": float(rng.uniform(0, 360)),
            "demand_mbps": 150.0,
        }
        for i in range(5)
    ]
    instance = instance_from_document(base_document)
    configuration = solve_min_drone(instance).configuration
    lam = verify(instance, configuration, target=0.0).lam
    grid = np.radians(np.arange(0.0, 120.0, 0.005))
    loads = [instance.app_load(a.id) for a in instance.applications]
    values = orientation_lambda(
        grid,
        (0, 0),
        instance.ground_station,
        instance.app_positions,
        np.zeros(5),
        loads,
        instance.profile,
    )
    assert lam >= min(1.0, values.max()) - 1e-9


def test_apps_aim_at_the_ground_station(paper_instances):
    """Every application's yaw points its radio at the GS."""
    instance = paper_instances["exp3-before"]
    for pose in solve_min_drone(instance).configuration.applications:
        assert math.cos(pose.yaw - math.atan2(-pose.y, -pose.x)) == pytest.approx(1.0)
