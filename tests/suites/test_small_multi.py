"""The ``small-multi`` suite: the documented make-up, deterministic, and solvable at lambda 1.

The committed folder is what the generator writes (two instances are rebuilt and compared byte
for byte; the whole suite takes about 70 s), every instance has a fixed GS at the origin and
one or two candidates, and the multi-sink MILP serves one instance at lambda 1 with no more
relays than two-step-assign, through the verifier.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from skyhaul_opt import solve
from skyhaul_opt.fileio import dumps_json
from skyhaul_opt.instance import read_instance
from skyhaul_opt.suites import small_multi
from skyhaul_opt.suites.small_multi import (
    APP_COUNTS,
    APP_DISTANCE_M,
    DRAWS,
    SITE_COUNTS,
    small_multi_document,
)

FOLDER = Path(__file__).resolve().parents[2] / "instances" / "small-multi"


def test_the_suite_is_24_instances_of_the_documented_make_up(monkeypatch):
    """2-4 apps x 2-3 GS sites x 4 draws, in that order."""
    calls = []
    monkeypatch.setattr(small_multi, "small_multi_document", lambda *k: calls.append(k) or {})
    assert len(small_multi.small_multi_documents(3)) == 24
    assert calls == [
        (3, apps, sites, draw)
        for apps in APP_COUNTS
        for sites in SITE_COUNTS
        for draw in range(DRAWS)
    ]


@pytest.mark.parametrize(("apps", "sites", "draw"), [(2, 2, 0), (3, 3, 1)])
def test_committed_files_are_what_the_generator_writes(apps, sites, draw):
    """Rebuilding an instance from its seed gives the committed file byte for byte."""
    document = small_multi_document(1, apps, sites, draw)
    path = FOLDER / f"{document['name']}.json"
    assert path.read_text() == dumps_json(document)


def test_manifest_and_every_instance_have_the_documented_sites():
    """24 files; a fixed GS at the origin, 1-2 candidates; every app near some site."""
    manifest = json.loads((FOLDER / "suite.json").read_text())
    assert (
        manifest["command"] == "skyhaul generate small-multi --out instances/small-multi --seed 1"
    )
    assert len(manifest["instances"]) == 24
    uplinks = 0
    for name in manifest["instances"]:
        instance = read_instance(FOLDER / name)
        sites = instance.sites
        assert 2 <= len(sites) <= 3 and instance.multi_gs
        assert sites[0].fixed and (sites[0].x, sites[0].y) == (0.0, 0.0)
        assert not any(s.fixed for s in sites[1:])
        uplinks += any(s.uplink is not None for s in sites)
        for app in instance.applications:
            nearest = min(math.hypot(app.x - s.x, app.y - s.y) for s in sites)
            assert nearest <= APP_DISTANCE_M[1] + 1e-6
    assert uplinks == 12  # every other draw


def test_milp_serves_an_instance_with_no_more_relays_than_two_step_assign():
    """Both verified at lambda 1; the MILP (seeded by two-step-assign) is never worse."""
    instance = read_instance(FOLDER / "small-multi-a2-g2-00.json")
    assign = solve(instance, "two-step-assign", 1.0)
    exact = solve(instance, "milp", 1.0, time_limit=5, threads=1)
    assert assign.feasible and exact.feasible, (assign.message, exact.message)
    assert exact.report.feasible and exact.relays <= assign.relays
