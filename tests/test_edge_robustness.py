"""No reported configuration changes verdict under tiny perturbations (issue 10.8, hypothesis).

Random small instances (skyhaul_opt.instance.random_instances) are solved by every heuristic
through ``skyhaul_opt.solve`` (which verifies); every yaw is then turned by +-1e-6 deg
and every relay and the GS moved by 1e-6 m in a random direction, and the verifier must give
the same verdict and the same ``lambda`` (to 1e-6). Before the shared tie rule and the solver
margins (skyhaul_opt.margins) such perturbations flipped sector ties, dropped links whose raw
capacity sat on the 100 Mbps threshold, and (with the 1e-6 m position tolerance) moved the GS
"off the origin".
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from skyhaul_opt import MilpParams, solve
from skyhaul_opt.configuration.model import Configuration, NodePose
from skyhaul_opt.errors import SkyhaulError
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.instance.random_instances import random_document
from skyhaul_opt.verifier import verify

YAW_DEG = 1e-6
SHIFT_M = 1e-6
METHODS = ("min-drone", "steiner-mst", "air-part", "maxcap", "two-step")


def perturbed(configuration: Configuration, rng: np.random.Generator) -> Configuration:
    """Every GS and relay yaw +-1e-6 deg and position 1e-6 m off; applications yaw only."""

    def move(pose: NodePose, shift: bool) -> NodePose:
        yaw = pose.yaw + rng.choice([-1.0, 1.0]) * math.radians(YAW_DEG)
        if not shift:
            return NodePose(pose.id, pose.x, pose.y, yaw)
        angle = rng.uniform(0.0, 2 * math.pi)
        x = pose.x + SHIFT_M * math.cos(angle)
        y = pose.y + SHIFT_M * math.sin(angle)
        return NodePose(pose.id, x, y, yaw)

    return Configuration(
        move(configuration.ground_station, True),
        tuple(move(r, True) for r in configuration.relays),
        tuple(move(a, False) for a in configuration.applications),
        configuration.routes,
    )


def instance_of(seed: int, count: int, radius: float, gs_radios, relay_radios: int):
    rng = np.random.default_rng(seed)
    document = random_document(
        rng, f"edge-{seed}", count, radius, gs_radios=gs_radios, relay_radios=relay_radios
    )
    return instance_from_document(document)


@settings(
    max_examples=30,  # 30 draws x 5 methods x 3 perturbations: about 50 s
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    seed=st.integers(0, 2**31 - 1),
    count=st.integers(1, 3),
    radius=st.floats(150.0, 700.0),
    gs_radios=st.sampled_from([2, 3, "unlimited"]),
    relay_radios=st.sampled_from([2, 3]),
)
def test_reported_configurations_keep_their_verdict_under_perturbation(
    seed, count, radius, gs_radios, relay_radios
):
    """Every solution of every heuristic keeps its verdict and lambda under 1e-6 changes."""
    instance = instance_of(seed, count, radius, gs_radios, relay_radios)
    rng = np.random.default_rng(seed)
    for method in METHODS:
        try:
            result = solve(instance, method)
        except SkyhaulError:
            continue  # refused: nothing reported, nothing to perturb
        if not result.feasible:
            continue  # nothing reported at the target, nothing to perturb
        solution, report = result.solution, result.report
        for _ in range(3):
            moved = verify(instance, perturbed(solution.configuration, rng), target=report.target)
            assert moved.feasible == report.feasible, (method, moved.reasons)
            assert moved.lam == pytest.approx(report.lam, abs=1e-6), method


def test_the_milp_on_a_coarse_grid_keeps_its_verdict_under_perturbation():
    """The MILP (tiny coarse grid, no seeds) reports no edge configuration."""
    instance = instance_of(5, 2, 420.0, 3, 3)
    from skyhaul_opt.formulations.grid import GridParameters

    # 30 deg sites and GS yaws in 30 deg steps: many neighbours exactly on sector boundaries,
    # whose combos the tables must not offer
    grid = GridParameters(ring_step_m=100.0, angle_step_deg=30.0, segment_step_m=100.0, yaw_count=4)
    result = solve(instance, "milp", params=MilpParams(grid=grid), auto_seed=False)
    assert result.feasible, f"milp: {result.message}"  # a verdict to perturb, not a skip
    solution, report = result.solution, result.report
    rng = np.random.default_rng(0)
    for _ in range(5):
        moved = verify(instance, perturbed(solution.configuration, rng), target=report.target)
        assert moved.feasible == report.feasible, moved.reasons
        assert moved.lam == pytest.approx(report.lam, abs=1e-6)
