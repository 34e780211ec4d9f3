"""Shared trunks: the weighted Fermat point is the brute-force optimum; trunks save relays.

It proves that the split point minimizes the weighted sum of distances (against a 1 m grid),
that every trunk trial has fewer relays than the tails it replaces, and that lns shares a
trunk between applications on close bearings with an unlimited GS (where every chain has its
own GS radio and re-chaining alone cannot help), through the verifier.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from skyhaul_opt.heuristics.lns.moves import exclusive_tail
from skyhaul_opt.heuristics.lns.search import solve_lns
from skyhaul_opt.heuristics.lns.trunks import split_point, trunk_trials
from skyhaul_opt.heuristics.two_step import solve_two_step
from skyhaul_opt.heuristics.working import Working
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.verifier import verify

coordinate = st.floats(-500.0, 500.0)


@settings(max_examples=30, deadline=None)
@given(
    st.tuples(coordinate, coordinate),
    st.tuples(coordinate, coordinate),
    st.tuples(st.floats(0.5, 3.0), st.floats(0.5, 3.0), st.floats(0.5, 3.0)),
)
def test_the_split_point_is_the_weighted_fermat_point(a, b, weights):
    """No point of a 1 m grid around it has a lower weighted sum of distances (up to 1 m)."""
    junction = np.zeros(2)
    terminals = np.array([junction, a, b])
    w = np.array(weights)

    def cost(points):
        gaps = np.hypot(*(points[:, None, :] - terminals[None, :, :]).transpose(2, 0, 1))
        return gaps @ w

    found = split_point(junction, np.array(a), np.array(b), weights)
    low, high = terminals.min(axis=0) - 1, terminals.max(axis=0) + 1
    xs, ys = np.meshgrid(np.arange(low[0], high[0], 1.0), np.arange(low[1], high[1], 1.0))
    best = cost(np.column_stack([xs.ravel(), ys.ravel()])).min()
    # the grid's best is no better than the optimum; Nelder-Mead stops within 0.5 m of it
    assert cost(found[None, :])[0] <= best + 0.5 * w.sum()


def _fan(spread: float, radios: int = 3):
    """Three applications 900-1000 m out on bearings ``spread`` apart, light demands."""
    document = {
        "name": "fan",
        "radio_profile": "wap60g-paper",
        "ground_station": {"radios": "unlimited"},
        "relays": {"radios": radios},
        "applications": [
            {"id": "A", "r": 1000, "theta_deg": 0, "demand_mbps": 100},
            {"id": "B", "r": 1000, "theta_deg": spread, "demand_mbps": 120},
            {"id": "C", "r": 900, "theta_deg": -spread, "demand_mbps": 80},
        ],
    }
    return instance_from_document(document)


@pytest.mark.parametrize("spread", [5.0, 10.0, 20.0])
def test_every_trunk_trial_has_fewer_relays_than_the_tails_it_replaces(spread):
    """Trials are only proposed where the sized trunk and branches need fewer relays."""
    instance = _fan(spread)
    working = Working(instance, solve_two_step(instance, 1.0).configuration)
    tails = {}
    for app in ("A", "B", "C"):
        chain, junction = exclusive_tail(working, app)
        tails[app] = set(chain[junction + 1 : -1])
    trials = list(trunk_trials(working, 1.0))
    assert trials
    for trial in trials:
        changed = [app for app in tails if not tails[app] <= set(trial.relays)]
        replaced = set().union(*(tails[app] for app in changed))
        added = set(trial.relays) - set(working.relays)
        assert len(changed) == 2 and len(added) < len(replaced)


@pytest.mark.parametrize("spread", [5.0, 10.0, 20.0])
def test_lns_shares_a_trunk_on_close_bearings_with_an_unlimited_gs(spread):
    """Two-step gives every chain its own GS radio (6 relays); lns shares one trunk (5)."""
    instance = _fan(spread)
    seed = solve_two_step(instance, 1.0).configuration
    output = solve_lns(instance, 1.0)
    assert output.statistics["trunks"] >= 1
    assert seed.relay_count == 6 and output.configuration.relay_count <= 5
    assert verify(instance, output.configuration, target=1.0).feasible
    app_of = {s.id: s.app for s in instance.sessions}
    routes = output.configuration.routes
    shared = [
        relay
        for relay in output.configuration.relays
        if len(
            {app_of[sid] for sid, shares in routes.items() for sh in shares if relay.id in sh.path}
        )
        > 1
    ]
    assert shared  # a relay that carries two applications' sessions: the trunk
