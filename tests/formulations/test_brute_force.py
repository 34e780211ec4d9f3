"""The MILP optimum equals exhaustive enumeration scored by the verifier (issue 3).

On tiny instances (1-2 apps, up to 12 candidate sites, 2-3 yaws) the enumeration covers every
subset of sites (by size), every yaw choice of the GS and the relays, and every simple-path
routing through the chosen relays (applications aim at their next hop, as in the model; an
application with two sessions aims at one neighbour).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from skyhaul_opt.configuration import Configuration, NodePose, PathShare
from skyhaul_opt.instance import GS_ID
from skyhaul_opt.verifier import verify


def _paths(source, sink, relays):
    """Every simple path from source to sink through an ordered subset of the relays."""
    for length in range(len(relays) + 1):
        for middle in itertools.permutations(relays, length):
            yield (source, *middle, sink)


def _hopeless(instance, routing, position, target):
    """True when some link cannot carry its load even perfectly aligned (no yaw can help)."""
    demand = [s.demand for s in instance.sessions]
    load = {}
    for k, path in enumerate(routing):
        for u, v in itertools.pairwise(path):
            key = frozenset((u, v))
            load[key] = load.get(key, 0.0) + demand[k]
    for key, value in load.items():
        u, v = tuple(key)
        dist = math.dist(position[u], position[v])
        if instance.profile.aligned(dist) < max(target * value, 1e-9):
            return True
    return False


def _configurations(instance, grid, subset, target):
    """Every configuration on the given relay sites (all of them used)."""
    names = [f"R{k}" for k in range(len(subset))]
    position = {GS_ID: (0.0, 0.0), **{a.id: (a.x, a.y) for a in instance.applications}}
    position.update({n: tuple(grid.sites[i]) for n, i in zip(names, subset, strict=True)})
    per_session = [list(_paths(s.source, s.sink, names)) for s in instance.sessions]
    site_yaws = [grid.site_yaws[i] for i in subset]
    for routing in itertools.product(*per_session):
        used = {n for path in routing for n in path if n in names}
        if used != set(names):
            continue
        first_hop = {}
        consistent = True
        for session, path in zip(instance.sessions, routing, strict=True):
            hop = path[1] if session.direction == "upstream" else path[-2]
            if first_hop.setdefault(session.app, hop) != hop:
                consistent = False
        if not consistent or _hopeless(instance, routing, position, target):
            continue
        apps = []
        for app in instance.applications:
            tx, ty = position[first_hop[app.id]]
            apps.append(NodePose(app.id, app.x, app.y, math.atan2(ty - app.y, tx - app.x)))
        routes = {
            s.id: (PathShare(p, 1.0),) for s, p in zip(instance.sessions, routing, strict=True)
        }
        for gs_yaw in grid.gs_yaws:
            for yaws in itertools.product(*site_yaws):
                relays = [NodePose(n, *position[n], y) for n, y in zip(names, yaws, strict=True)]
                yield Configuration(
                    NodePose(GS_ID, 0, 0, gs_yaw), tuple(relays), tuple(apps), routes
                )


def brute_force_min_relays(instance, grid, target, max_relays):
    """Fewest relays of a verifier-feasible configuration at the target, or None."""
    for size in range(max_relays + 1):
        for subset in itertools.combinations(range(len(grid.sites)), size):
            for configuration in _configurations(instance, grid, subset, target):
                if verify(instance, configuration, target=target, fairness=False).feasible:
                    return size
    return None


def brute_force_max_lambda(instance, grid, budget):
    """Best verified lambda with at most ``budget`` relays (0 when nothing is valid)."""
    best = 0.0
    for size in range(budget + 1):
        for subset in itertools.combinations(range(len(grid.sites)), size):
            for configuration in _configurations(instance, grid, subset, 0.0):
                report = verify(instance, configuration, target=0.0, fairness=False)
                if report.feasible:
                    best = max(best, report.lam)
    return best


CASES = list(range(24))
LIMIT = 2  # relays: the MILP minimizes relays subject to at most LIMIT, and so does the search


@pytest.mark.parametrize("index", CASES)
def test_milp_min_relays_equals_enumeration(
    index, make_tiny_instance, make_tiny_grid, milp_on_grid
):
    """Minimum relays (at most 2) at lambda = 1 or 0.8 match the enumeration."""
    rng = np.random.default_rng(1000 + index)
    instance = make_tiny_instance(rng, index)
    sites = 12 if index % 4 == 0 else 7
    yaws = 2 if sites == 12 else 3
    grid = make_tiny_grid(instance, rng, sites, yaws)
    target = 1.0 if index % 3 else 0.8
    status, objective, configuration, report = milp_on_grid(
        instance, grid, target, relay_limit=LIMIT
    )
    if status == "infeasible":
        assert brute_force_min_relays(instance, grid, target, LIMIT) is None
        return
    assert status == "optimal"
    assert report.feasible and report.lam >= target - 1e-6, report.reasons
    assert configuration.relay_count == round(objective)
    assert brute_force_min_relays(instance, grid, target, round(objective)) == round(objective)


@pytest.mark.parametrize("index", CASES[:12])
def test_milp_budget_lambda_equals_enumeration(
    index, make_tiny_instance, make_tiny_grid, milp_on_grid
):
    """Max lambda with at most 0 or 1 relay matches the enumeration to 1e-6."""
    rng = np.random.default_rng(2000 + index)
    instance = make_tiny_instance(rng, index)
    grid = make_tiny_grid(instance, rng, 8, 3)
    budget = index % 2
    expected = brute_force_max_lambda(instance, grid, budget)
    status, objective, configuration, report = milp_on_grid(instance, grid, budget=budget)
    if expected == 0.0:  # no valid configuration: lambda must be positive in the model
        assert status == "infeasible"
        return
    assert status == "optimal"
    assert objective == pytest.approx(expected, abs=1e-6)
    assert report.feasible and report.lam == pytest.approx(expected, abs=1e-6)
    assert configuration.relay_count <= budget
