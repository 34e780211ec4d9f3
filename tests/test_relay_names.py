"""Applications named like generated relays (or like the GS) solve with every method.

Before relay ids avoided application ids, an application ``R1`` made two-step, air-part and
maxcap report a solvable instance infeasible (their own relay ``R1`` collided with it), the
MILP's decoded configuration was rejected and steiner-mst crashed.
"""

from __future__ import annotations

import pytest

from skyhaul_opt import MilpParams, MilpSteinerParams, solve
from skyhaul_opt.configuration import Configuration, NodePose
from skyhaul_opt.formulations.grid import GridParameters
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.verifier import verify

NAME_SETS = [("R1", "R2"), ("RR1", "r1"), ("r2", "R3"), ("gs", "GS1")]
# A coarse grid along the two GS-application segments: the MILPs solve in well under a second.
GRID = GridParameters(
    ring_step_m=100, angle_step_deg=30, segment_step_m=50, corridor_m=20, yaw_count=2
)


def _instance(ids: tuple[str, str], radius: float = 500.0):
    """Two applications out of direct reach (500 and 450 m), on the axes of back-to-back relays."""
    return instance_from_document(
        {
            "name": "names",
            "radio_profile": "wap60g-paper",
            "ground_station": {"radios": "unlimited"},
            "relays": {"radios": 2, "offsets_deg": [0, 180]},
            "applications": [
                {"id": ids[0], "x": radius, "y": 0.0, "demand_mbps": 300},
                {"id": ids[1], "x": 0.0, "y": 0.9 * radius, "demand_mbps": 300},
            ],
        }
    )


def _check(instance, result):
    assert result.feasible, result.message
    solution, report = result.solution, result.report
    relays = {r.id for r in solution.configuration.relays}
    apps = {a.id.casefold() for a in instance.applications}
    assert report.feasible
    assert not {r.casefold() for r in relays} & apps
    assert verify(instance, solution.configuration, target=solution.target_lambda).feasible


@pytest.mark.parametrize("ids", NAME_SETS)
@pytest.mark.parametrize(
    "method",
    [
        "two-step",
        "air-part",
        "maxcap",
        "steiner-mst",
        "milp-steiner",
    ],
)
def test_every_relay_method_solves_with_relay_like_application_ids(method, ids):
    """The relays get ids no application has, and the verifier accepts the solution."""
    instance = _instance(ids)
    params = MilpSteinerParams(grid=GRID) if method == "milp-steiner" else None
    result = solve(instance, method, params=params)
    _check(instance, result)
    assert result.configuration.relay_count >= 1


@pytest.mark.parametrize("ids", NAME_SETS)
def test_the_milp_decodes_relay_ids_apart_from_application_ids(ids):
    """The MILP (seeded with two-step's configuration) decodes relays with fresh ids."""
    instance = _instance(ids)
    two_step = solve(instance, "two-step")
    two_step.raise_for_status()
    seed = two_step.configuration
    result = solve(instance, "milp", params=MilpParams(grid=GRID), seeds=(seed,), auto_seed=False)
    _check(instance, result)
    assert result.configuration.relay_count >= 1


@pytest.mark.parametrize("ids", NAME_SETS)
def test_min_drone_solves_with_relay_like_application_ids(ids):
    """Without relays nothing is generated; applications named R1 or gs are plain nodes."""
    instance = _instance(ids, radius=200.0)
    _check(instance, solve(instance, "min-drone"))


def test_the_verifier_rejects_a_relay_whose_id_is_an_application_id():
    """A configuration reusing an application's id for a relay is refused, with the reason."""
    instance = _instance(("R1", "A2"))
    two_step = solve(instance, "two-step")
    two_step.raise_for_status()
    good = two_step.configuration
    relay = good.relays[0]
    clash = NodePose("R1", relay.x, relay.y, relay.yaw)
    routes = {sid: [("R1" if n == relay.id else n) for n in good.path(sid)] for sid in good.routes}
    bad = Configuration.with_paths(
        good.ground_station,
        [clash, *good.relays[1:]],
        list(good.applications),
        routes,
    )
    report = verify(instance, bad, target=0.0)
    assert not report.feasible
    assert any('"R1" is used by more than one UAV' in reason for reason in report.reasons)
