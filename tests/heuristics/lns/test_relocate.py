"""Relocation: a removal that plain re-routing cannot repair is repaired by moving neighbours.

It proves that relocating a relay never weakens its weakest link's optimistic lambda and keeps
the safety distance, and that on a chain of uniform short hops the middle relay's removal is
refused as it stands but accepted (by the verifier) once its two neighbours move towards it.
"""

from __future__ import annotations

import numpy as np

from skyhaul_opt.configuration.model import Configuration, NodePose
from skyhaul_opt.heuristics.lns.moves import remove_relay
from skyhaul_opt.heuristics.lns.relocate import relocate, remove_and_relocate
from skyhaul_opt.heuristics.orient_all import orient_configuration
from skyhaul_opt.heuristics.solve_orient import orientation_lambda
from skyhaul_opt.heuristics.working import Working
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.margins import safe_range
from skyhaul_opt.verifier import verify


def _chain(spacing_m: float, relays: int):
    """One application 1000 m east, a straight chain of ``relays`` relays ``spacing_m`` apart."""
    document = {
        "name": "line",
        "radio_profile": "wap60g-paper",
        "ground_station": {"radios": "unlimited"},
        "relays": {"radios": 2},
        "applications": [{"id": "A", "x": 1000.0, "y": 0.0, "demand_mbps": 100}],
    }
    instance = instance_from_document(document)
    poses = [NodePose(f"R{k}", spacing_m * k, 0.0) for k in range(1, relays + 1)]
    path = ["GS", *(p.id for p in poses), "A"]
    paths = {s.id: path if s.direction == "downstream" else path[::-1] for s in instance.sessions}
    routes = Configuration.with_paths(NodePose("GS", 0.0, 0.0), poses, [], paths).routes
    return instance, orient_configuration(instance, poses, dict(routes))


def _weakest(working: Working, relay: str) -> float:
    around = working.neighbours(relay)
    names = sorted(around)
    layout = working.instance.relay_radios
    yaws = np.linspace(0.0, layout.period, 72, endpoint=False)
    lam = orientation_lambda(
        yaws,
        working.position[relay],
        layout,
        np.array([working.position[n] for n in names]),
        np.zeros(len(names)),
        np.array([around[n] for n in names]),
        working.instance.profile,
    )
    return float(lam.max())


def test_relocating_never_weakens_the_weakest_link_and_keeps_apart():
    """A relay off the line moves to a point at least as good, never closer than safety."""
    instance, configuration = _chain(250.0, 3)
    working = Working(instance, configuration)
    working.position["R2"] = np.array([480.0, 60.0])
    before = _weakest(working, "R2")
    relocate(working, "R2", 1.0)
    assert _weakest(working, "R2") >= before - 1e-12
    others = [p for n, p in working.position.items() if n != "R2"]
    gaps = np.hypot(*(np.array(others) - working.position["R2"]).T)
    assert gaps.min() >= instance.flight.safety_distance


def test_a_removal_the_neighbours_cannot_absorb_is_repaired_by_relocating_them():
    """Hops of 250 m, 400 m allowed: without R2 the gap is 500 m; moved, hops of 333 m pass."""
    instance, configuration = _chain(250.0, 3)
    assert 300.0 < float(safe_range(instance.profile, 100.0)) < 500.0
    working = Working(instance, configuration)
    assert verify(instance, configuration, target=1.0).feasible
    plain = list(remove_relay(working, "R2"))
    assert plain and not any(
        verify(instance, t.configuration(), target=1.0).feasible for t in plain
    )
    (trial,) = remove_and_relocate(working, "R2", 1.0)
    assert sorted(trial.relays) == ["R1", "R3"]
    report = verify(instance, trial.configuration(), target=1.0)
    assert report.feasible, report.reasons
