"""The chain bound: exact on hand cases, and never above any verified configuration."""

from __future__ import annotations

import numpy as np
import pytest

from skyhaul_opt.bounds import chain_lower_bound
from skyhaul_opt.errors import SkyhaulError
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.instance.random_instances import random_document
from skyhaul_opt.solve import solve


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
            solution, report = solve(instance, method, target_lambda=1.0)
        except SkyhaulError:
            continue
        assert report.feasible
        assert solution.configuration.relay_count >= bound, method
        checked += 1
    assert checked, "at least one method finds a configuration"
