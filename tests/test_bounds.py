"""The bounds: exact on hand cases, and never beaten by any verified configuration.

The chain bound (relays) is never above a verified configuration's relay count; the GS
capacity bound (lambda) is never below a verified configuration's lambda.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

from skyhaul_opt import solve
from skyhaul_opt.bounds import best_link_capacity, chain_lower_bound, gs_capacity_bound
from skyhaul_opt.capacity.profile import RadioProfile
from skyhaul_opt.errors import SkyhaulError
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.instance.random_instances import random_document


def _one_app(radius: float, demand: float) -> dict:
    return {
        "name": "one",
        "radio_profile": "wap60g-paper",
        "ground_station": {"radios": 2},
        "relays": {"radios": 2},
        "applications": [{"id": "A1", "r": radius, "theta_deg": 30.0, "demand_mbps": demand}],
    }


@pytest.mark.parametrize("hops", [1, 2, 3, 5])
def test_the_bound_counts_the_hops_of_the_aligned_range(hops):
    """At exactly n aligned ranges the bound is n - 1 relays; a metre more needs one more."""
    reach = float(instance_from_document(_one_app(100.0, 450.0)).profile.max_range(450.0))
    exact = instance_from_document(_one_app(hops * reach, 450.0))
    beyond = instance_from_document(_one_app(hops * reach + 1.0, 450.0))
    assert chain_lower_bound(exact) == hops - 1
    assert chain_lower_bound(beyond) == hops


def test_the_bound_is_the_worst_session_not_the_sum():
    """Relays may be shared, so two sessions of 2 hops each still give a bound of 1."""
    document = _one_app(500.0, 450.0)
    document["applications"].append(
        {"id": "A2", "r": 500.0, "theta_deg": 40.0, "demand_mbps": 450.0}
    )
    assert chain_lower_bound(instance_from_document(document)) == 1


@pytest.mark.parametrize("seed", range(24))
def test_the_bound_is_never_above_a_verified_configuration(seed):
    """Random instances: every configuration the verifier accepts at lambda = 1 has >= bound."""
    rng = np.random.default_rng(900 + seed)
    document = random_document(
        rng, f"r{seed}", 1 + seed % 4, 250.0 + 60.0 * seed, relay_radios=2 + seed % 2
    )
    instance = instance_from_document(document)
    bound = chain_lower_bound(instance)
    assert bound is not None
    checked = 0
    for method in ("two-step", "air-part", "maxcap"):
        try:
            result = solve(instance, method, target_lambda=1.0)
        except SkyhaulError:  # refused before any work
            continue
        if not result.feasible:  # nothing verified at lambda = 1
            continue
        solution, report = result.solution, result.report
        assert report.feasible
        assert solution.configuration.relay_count >= bound, method
        checked += 1
    assert checked, "at least one method finds a configuration"


def _apps_document(gs_radios, apps, safety: float | None = None) -> dict:
    """A document with the paper's profile; ``apps`` are ``(x, y, demand[, direction])``."""
    document = {
        "name": "gs",
        "radio_profile": "wap60g-paper",
        "ground_station": {"radios": gs_radios},
        "relays": {"radios": 2},
        "applications": [
            {"id": f"A{i + 1}", "x": x, "y": y, "demand_mbps": demand, "direction": rest[0]}
            if rest
            else {"id": f"A{i + 1}", "x": x, "y": y, "demand_mbps": demand}
            for i, (x, y, demand, *rest) in enumerate(apps)
        ],
    }
    if safety is not None:
        document["flight"] = {"safety_distance_m": safety}
    return document


def test_one_gs_radio_shared_by_two_sessions_of_700_mbps():
    """One GS radio, 1400 Mbps in all: lambda <= 1000 / 1400, and min-drone attains it.

    Both applications sit on one bearing within 40 m, where the aligned capacity is still the
    1000 Mbps cap, so the direct links of min-drone load the single GS radio exactly to the
    bound: the bound is tight here.
    """
    instance = instance_from_document(_apps_document(1, [(20.0, 0.0, 700.0), (35.0, 0.0, 700.0)]))
    bound = gs_capacity_bound(instance)
    assert bound.lam == pytest.approx(1000.0 / 1400.0)
    assert bound.limit == "gs radios"
    assert bound.gs_radios == 1
    assert bound.best_first_hop == pytest.approx(1000.0)
    assert bound.total_demand == pytest.approx(1400.0)
    assert bound.describe() == (
        "lambda <= 0.7143 (1 GS radio x 1000 Mbps best first hop / 1400 Mbps total demand)"
    )
    assert bound.proves_unreachable(1.0)
    result = solve(instance, "min-drone")
    assert result.feasible, result.message
    assert result.lam == pytest.approx(bound.lam, abs=1e-9)


def test_an_unlimited_gs_leaves_only_the_applications():
    """An unlimited GS has no GS part: the application with the largest load limits.

    Two sessions of 600 Mbps at one application (both directions) share its single radio:
    lambda <= 1000 / 1200, however much the GS could carry.
    """
    document = _apps_document(
        "unlimited", [(100.0, 0.0, 300.0), (0.0, 150.0, 600.0, "both"), (-90.0, 0.0, 900.0)]
    )
    bound = gs_capacity_bound(instance_from_document(document))
    assert bound.gs_radios is None
    assert [p.name for p in bound.parts] == ["application A1", "application A2", "application A3"]
    assert bound.limit == "application A2"
    assert bound.lam == pytest.approx(1000.0 / 1200.0)
    assert bound.total_demand == pytest.approx(300.0 + 1200.0 + 900.0)
    assert bound.describe().startswith("lambda <= 0.8333 (application A2: 1 radio x 1000 Mbps")


def test_an_application_demand_above_the_cap():
    """A session above the 1000 Mbps cap cannot be served in full even with 4 GS radios."""
    document = _apps_document(4, [(100.0, 0.0, 1250.0), (0.0, 120.0, 200.0)])
    bound = gs_capacity_bound(instance_from_document(document))
    assert bound.limit == "application A1"
    assert bound.lam == pytest.approx(0.8)
    gs_part = bound.parts[0]
    assert (gs_part.name, gs_part.radios) == ("gs radios", 4)
    assert gs_part.lam == pytest.approx(4000.0 / 1450.0)


def test_the_first_hop_is_no_shorter_than_the_safety_distance():
    """With a 100 m safety distance no GS link is shorter, so C* is the capacity at 100 m."""
    document = _apps_document(2, [(150.0, 0.0, 900.0), (0.0, 150.0, 900.0)], safety=100.0)
    instance = instance_from_document(document)
    bound = gs_capacity_bound(instance)
    expected = float(instance.profile.aligned(100.0))
    assert expected < instance.profile.cap
    assert bound.best_first_hop == pytest.approx(expected)
    assert bound.lam == pytest.approx(2 * expected / 1800.0)


def test_proves_unreachable_at_the_edge():
    """A target proves unreachable only when it exceeds the bound by more than 1e-9."""
    instance = instance_from_document(_apps_document(1, [(20.0, 0.0, 700.0), (35.0, 0.0, 700.0)]))
    bound = gs_capacity_bound(instance)
    assert not bound.proves_unreachable(bound.lam)
    assert not bound.proves_unreachable(bound.lam + 0.5e-9)
    assert bound.proves_unreachable(bound.lam + 2e-9)
    assert not bound.proves_unreachable(bound.lam - 1e-3)
    # the verifier's own slack: a target within lambda_abs of the bound may still be accepted
    assert not bound.proves_unreachable(bound.lam + 5e-7, tolerance=1e-6)


def _grid_best(profile: RadioProfile, low: float, free_ends: int) -> float:
    dist = np.linspace(low, low + 1000.0, 1001)[:, None, None]
    angles = np.linspace(0.0, 180.0, 91)
    u = angles[None, :, None] if free_ends >= 1 else np.zeros((1, 1, 1))
    v = angles[None, None, :] if free_ends >= 2 else np.zeros((1, 1, 1))
    return float(profile.clip(profile.raw(dist, u, v).max()))


@pytest.mark.parametrize("free_ends", [0, 1, 2])
@pytest.mark.parametrize(
    "coefficients",
    [
        (-1 / 176, -3 / 52, -45 / 572, 0.0, 0.0, 11100 / 11),  # wap60g-paper: angles only lose
        (-0.004, -0.05, 0.002, -0.5, 2.0, 900.0),  # a gain off boresight, growing with D
        (-0.002, 0.001, -0.001, 0.8, -1.0, 700.0),  # convex in the angle, best at D > 0
    ],
)
def test_best_link_capacity_is_the_supremum_over_lengths_and_angles(coefficients, free_ends):
    """The closed-form best capacity is never below a dense grid over (D, alpha_u, alpha_v).

    It also matches the grid to within its spacing, so it does not overstate much: off
    boresight gains (positive angular terms) are counted, which the aligned capacity misses.
    """
    profile = RadioProfile("test", *coefficients, threshold=100.0, cap=5000.0)
    for low in (0.0, 10.0, 60.0, 150.0):
        exact = best_link_capacity(profile, low, free_ends)
        grid = _grid_best(profile, low, free_ends)
        assert exact >= grid - 1e-9
        assert exact <= grid + 0.01 * max(grid, 1.0)


def test_best_link_capacity_of_a_surface_that_grows_with_distance_is_the_cap():
    """When the off-boresight term outgrows the distance loss, links reach the cap."""
    profile = RadioProfile("growing", 0.0, -0.01, 0.01, -1.0, 0.0, 900.0, cap=1000.0)
    assert best_link_capacity(profile, 10.0, 2) == 1000.0
    assert best_link_capacity(profile, 10.0, 0) == pytest.approx(890.0)


@settings(max_examples=12, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    count=st.integers(1, 4),
    gs_radios=st.integers(1, 4),
    radius=st.floats(120.0, 450.0),
    load_factor=st.floats(0.5, 1.6),
    budget=st.integers(0, 2),
)
def test_no_verified_configuration_beats_the_gs_capacity_bound(
    seed, count, gs_radios, radius, load_factor, budget
):
    """Random instances, 1-4 GS radios: every verified lambda is at most the bound.

    The demands are scaled to ``load_factor`` times what the GS radios carry at the cap (each
    kept below the cap, so that the instance stays solvable), which puts the bound below 1 on
    many draws. The methods that maximize lambda (min-drone, two-step with a relay budget) or
    reach a low target (maxcap at half the bound) are compared through the verifier's report.
    """
    rng = np.random.default_rng(seed)
    document = random_document(rng, "h", count, radius, gs_radios=gs_radios)
    apps = document["applications"]
    scale = load_factor * gs_radios * 1000.0 / sum(a["demand_mbps"] for a in apps)
    for app in apps:
        app["demand_mbps"] = round(min(app["demand_mbps"] * scale, 990.0), 3)
    instance = instance_from_document(document)
    bound = gs_capacity_bound(instance)
    assert bound.gs_radios == gs_radios
    assert bound.lam == min(p.lam for p in bound.parts)
    event("bound below 1" if bound.lam < 1 else "bound at least 1")
    runs = [
        ("min-drone", None, {}),
        ("two-step", 0.0, {"budget": budget, "time_limit": 1.0}),
        ("maxcap", min(1.0, 0.5 * bound.lam), {}),
    ]
    for method, target, keywords in runs:
        try:
            result = solve(instance, method, target, **keywords)
        except SkyhaulError:  # refused before any work
            continue
        if not result.feasible:  # nothing verified at the target
            continue
        report = result.report
        assert report.feasible
        assert report.lam <= bound.lam + 1e-9, (method, report.lam, bound.describe())
        assert not bound.proves_unreachable(report.lam)
    assert math.isfinite(bound.lam)


def test_bounds_of_a_multi_gs_instance_count_every_site():
    """two-clusters: chain bound 0 (each application beside a GS); the GS part sums all sites.

    Both sites have 3 radios: lambda * 1200 Mbps <= 6 C*; and the relays-free configuration
    with both GSs verifies, so the chain bound is met.
    """
    from skyhaul_opt import read_instance

    root = Path(__file__).resolve().parents[1]
    instance = read_instance(root / "instances" / "multi-gs" / "two-clusters.json")
    assert chain_lower_bound(instance) == 0
    bound = gs_capacity_bound(instance)
    (gs_part,) = [p for p in bound.parts if p.name == "gs radios (all sites)"]
    assert gs_part.radios == 6 and bound.gs_radios == 6 and gs_part.load == 1200.0
