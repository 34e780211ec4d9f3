"""The two-step heuristic and its baselines, through the solve pipeline and the verifier."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skyhaul_opt import solve
from skyhaul_opt.configuration import solution_document
from skyhaul_opt.errors import NoSolutionError
from skyhaul_opt.heuristics.contraction_region import contraction_points, disc_vertices
from skyhaul_opt.heuristics.radial import radial_step
from skyhaul_opt.heuristics.two_step import solve_two_step
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.verifier import verify

HEURISTICS = ("two-step", "air-part", "maxcap", "steiner-mst", "min-drone")


@pytest.mark.parametrize("method", HEURISTICS)
def test_every_method_is_verifier_feasible_on_every_paper_instance(method, paper_instances):
    """solve() verifies every configuration; none is rejected on the paper's experiments."""
    for instance in paper_instances.values():
        result = solve(instance, method)
        assert result.feasible, (method, instance.name, result.message)
        assert result.report.feasible, (method, instance.name, result.report.reasons)


@pytest.mark.parametrize("method", ("two-step", "air-part", "maxcap"))
def test_full_satisfaction_methods_reach_lambda_one(method, paper_instances):
    """maxcap, air-part and two-step reach lambda = 1 on every (feasible) paper instance."""
    for instance in paper_instances.values():
        result = solve(instance, method, target_lambda=1.0)
        assert result.feasible, (method, instance.name, result.message)
        assert result.lam >= 1 - 1e-6


def test_exp1_far_at_the_papers_threshold_needs_one_relay(paper_instances):
    """At lambda = 0.75 two-step contracts the two chains into the paper's single relay."""
    instance = paper_instances["exp1-far"]
    result = solve(instance, "two-step", target_lambda=0.75)
    assert result.feasible, result.message
    solution, report = result.solution, result.report
    assert solution.configuration.relay_count == 1
    assert report.lam == pytest.approx(0.79, abs=0.02)  # DESIGN §2: ~0.79 with one relay
    assert solution.statistics["radial_relays"] == 2


def test_exp1_near_contracts_two_relays_into_one(paper_instances):
    """At lambda = 1 the radial step's two chains become one shared relay."""
    result = solve(paper_instances["exp1-near"], "two-step")
    result.raise_for_status()
    solution = result.solution
    assert solution.statistics["radial_relays"] == 2
    assert solution.configuration.relay_count == 1


def test_same_input_same_configuration_bit_for_bit(paper_instances):
    """Two runs give identical solution documents (statistics aside: they hold times)."""
    for name in ("exp1-near", "exp2"):
        first = solve(paper_instances[name], "two-step")
        second = solve(paper_instances[name], "two-step")
        assert first.feasible and second.feasible, name
        a, b = solution_document(first.solution), solution_document(second.solution)
        assert a["configuration"] == b["configuration"]
        assert a["metrics"] == b["metrics"]


def _random_instance(rng, index):
    count = int(rng.integers(2, 5))
    apps = []
    while len(apps) < count:
        x, y = rng.uniform(-700, 700, 2)
        if math.hypot(x, y) < 60 or any(math.hypot(x - a["x"], y - a["y"]) < 40 for a in apps):
            continue
        apps.append(
            {
                "id": f"A{len(apps)}",
                "x": float(x),
                "y": float(y),
                "demand_mbps": float(rng.uniform(100, 600)),
            }
        )
    gs = {"radios": "unlimited"} if index % 8 else {"radios": int(rng.integers(2, 4))}
    return instance_from_document(
        {
            "name": f"random-{index}",
            "radio_profile": "wap60g-paper",
            "ground_station": gs,
            "relays": {"radios": int(rng.integers(2, 4))},
            "applications": apps,
        }
    )


def test_two_step_never_uses_more_relays_than_air_part_on_100_instances():
    """Contraction only removes relays: two-step <= air-part on 100 random instances.

    Draws where Air-Part finds no configuration at lambda = 1 are replaced by new ones.
    """
    rng = np.random.default_rng(2026)
    compared = 0
    for index in range(200):
        if compared == 100:
            break
        instance = _random_instance(rng, index)
        try:
            air = solve_two_step(instance, contract=False, yaw_step_deg=15.0)
        except NoSolutionError:
            continue
        two = solve_two_step(instance, yaw_step_deg=15.0)
        assert two.configuration.relay_count <= air.configuration.relay_count
        assert verify(instance, two.configuration, 1.0, fairness=False).feasible
        compared += 1
    assert compared == 100


def test_budget_mode_maximizes_lambda_within_the_relays(paper_instances):
    """With one relay exp1-far reaches ~0.79; with none, MinDrone's lambda or better."""
    instance = paper_instances["exp1-far"]
    one = solve(instance, "two-step", budget=1, yaw_step_deg=5.0)
    assert one.feasible, one.message
    assert one.relays <= 1 and one.lam == pytest.approx(0.79, abs=0.02)
    assert one.target_lambda == 0.0 and one.solution.target_lambda == 0.0
    none = solve(instance, "two-step", budget=0, yaw_step_deg=5.0)
    assert none.feasible, none.message
    assert none.configuration.relay_count == 0
    assert none.lam >= solve(instance, "min-drone").lam - 1e-3


def test_radial_step_zig_zags_three_radio_chains(base_document):
    """With 3-radio relays every relay's two links sit on boresights (no 30 deg loss)."""
    base_document["relays"] = {"radios": 3}
    base_document["applications"] = [{"id": "A", "r": 700, "theta_deg": 40, "demand_mbps": 300}]
    instance = instance_from_document(base_document)
    radial = radial_step(instance, 1.0)
    report = verify(instance, radial.configuration, 1.0)
    relays = {r.id for r in radial.configuration.relays}
    assert relays and report.feasible
    for link in report.links:
        if link.u in relays:
            assert abs(link.alpha_u) < 1e-6
        if link.v in relays:
            assert abs(link.alpha_v) < 1e-6


def test_disc_intersection_vertices_by_hand():
    """Two unit discs 1 apart cross at (0.5, +-sqrt(3)/2); a third far disc empties it."""
    centres = np.array([[0.0, 0.0], [1.0, 0.0]])
    vertices = disc_vertices(centres, np.array([1.0, 1.0]))
    assert np.allclose(sorted(vertices[:, 1]), [-math.sqrt(3) / 2, math.sqrt(3) / 2])
    assert np.allclose(vertices[:, 0], 0.5)
    points = contraction_points(centres, np.array([1.0, 1.0]))
    assert np.allclose(points[-1], [0.5, 0.0])  # the centroid
    far = np.vstack([centres, [[10.0, 0.0]]])
    assert len(contraction_points(far, np.array([1.0, 1.0, 1.0]))) == 0
    nested = contraction_points(np.array([[0.0, 0.0], [0.1, 0.0]]), np.array([5.0, 1.0]))
    assert len(nested) == 1 and np.hypot(*(nested[0] - [0.1, 0.0])) <= 1.0 + 1e-9


@pytest.mark.parametrize("radios", [2, 3])
def test_an_application_the_gs_reaches_directly_gets_no_relay(radios):
    """Rounding the zig-zag relaxation up must not leave a relay where one hop suffices.

    A 357 Mbps application 250 m away is inside the aligned range (about 338 m): MinDrone
    carries it at lambda = 1, and so must the radial step (found by the small suite).
    """
    document = {
        "name": "direct",
        "radio_profile": "wap60g-paper",
        "ground_station": {"radios": radios},
        "relays": {"radios": radios},
        "applications": [{"id": "A1", "x": 248.554, "y": -30.027, "demand_mbps": 357}],
    }
    instance = instance_from_document(document)
    direct = solve(instance, "min-drone", target_lambda=1.0)
    assert direct.feasible and direct.report.feasible
    for method in ("two-step", "air-part", "maxcap"):
        result = solve(instance, method, target_lambda=1.0)
        assert result.feasible, (method, result.message)
        assert result.report.feasible and result.configuration.relay_count == 0, method
