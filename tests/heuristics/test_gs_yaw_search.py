"""The cached GS yaw search: the exhaustive search's configuration, with far fewer yaws planned."""

from __future__ import annotations

import numpy as np
import pytest

from skyhaul_opt.heuristics.radial import radial_step
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.instance.random_instances import random_document


def _finite_gs_instances(count: int, seed: int = 11):
    rng = np.random.default_rng(seed)
    for k in range(count):
        size = int(rng.integers(2, 9))
        gs_radios = int(rng.integers(2, 5))
        relay_radios = int(rng.choice([2, 3, 4]))
        high = float(rng.choice([60.0, 300.0, 1000.0]))
        document = random_document(
            rng,
            f"finite-{k}",
            size,
            float(rng.uniform(150.0, 700.0)),
            gs_radios=gs_radios,
            relay_radios=relay_radios,
            demand_mbps=(10.0, high),
        )
        yield instance_from_document(document)


@pytest.mark.parametrize("target", [1.0, 0.6])
def test_cached_search_returns_the_exhaustive_searchs_configuration(target):
    """Both searches give the same configuration on 14 random finite-GS instances.

    Same yaw, relays, positions, plans and lambda, bit for bit, or both give nothing.
    """
    found = 0
    for instance in _finite_gs_instances(14):
        old = radial_step(instance, target, search="exhaustive")
        new = radial_step(instance, target)
        assert (old is None) == (new is None), instance.name
        if old is None:
            continue
        found += 1
        assert new.configuration == old.configuration, instance.name
        assert new.gs_yaw == old.gs_yaw and new.lam == old.lam, instance.name
        assert new.plans == old.plans and new.sector == old.sector, instance.name
    assert found >= 7  # the comparison is not vacuous


def test_cached_search_plans_fewer_yaws_on_a_loaded_gs():
    """With 20 applications on a 3-radio GS the bounds leave most candidate yaws unplanned."""
    rng = np.random.default_rng(21)
    document = random_document(rng, "n20", 20, 900.0, gs_radios=3, demand_mbps=(10.0, 60.0))
    instance = instance_from_document(document)
    old = radial_step(instance, search="exhaustive")
    new = radial_step(instance)
    assert new.configuration == old.configuration
    assert new.candidates < old.candidates / 2


def test_an_unknown_search_is_refused():
    """radial_step names the searches it knows instead of silently picking one."""
    document = random_document(np.random.default_rng(1), "one", 1, 100.0, gs_radios=2)
    with pytest.raises(ValueError, match="cached, exhaustive"):
        radial_step(instance_from_document(document), search="fast")


def test_a_plan_over_budget_is_given_up_and_one_within_is_unchanged():
    """plan_at's early stop only gives up plans the caller would have dropped.

    With each GS radio's bound at the yaw as floors, a budget one relay short of the full plan
    gives ``None``, and a budget equal to it gives exactly the plan planned without a budget.
    """
    from skyhaul_opt.heuristics.gs_yaw_search import PartitionBounds
    from skyhaul_opt.heuristics.radial import plan_at, yaw_candidates

    checked = 0
    for instance in _finite_gs_instances(12, seed=5):
        yaws = np.asarray(yaw_candidates(instance, 5.0), dtype=float)
        bounds = PartitionBounds(instance, yaws, 1.0)
        for j in range(0, len(yaws), max(1, len(yaws) // 4)):
            full = plan_at(instance, float(yaws[j]), 1.0)
            if full is None:
                continue
            floors = bounds.at_yaw(j, float(yaws[j]))
            count = sum(p.relays for p in full[0].values())
            assert sum(floors.values()) <= count  # the floors are lower bounds
            short = plan_at(instance, float(yaws[j]), 1.0, budget=count - 1, floors=floors)
            assert short is None
            within = plan_at(instance, float(yaws[j]), 1.0, budget=count, floors=floors)
            assert within == full
            checked += 1
    assert checked >= 10  # the check is not vacuous
