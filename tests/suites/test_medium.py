"""The ``medium`` suite: the documented make-up, deterministic, and two-step reaches lambda 1.

The committed folder is what the generator writes (a few instances are rebuilt and compared
byte for byte; the whole suite takes about 18 s), and two-step serves the cheapest instances
at lambda 1 through the verifier.
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import pytest

from skyhaul_opt import solve
from skyhaul_opt.fileio import dumps_json
from skyhaul_opt.instance import read_instance
from skyhaul_opt.suites import medium
from skyhaul_opt.suites.medium import APP_COUNTS, RELAY_RADIOS, gs_choices, medium_document

FOLDER = Path(__file__).resolve().parents[2] / "instances" / "medium"


def test_the_suite_is_32_instances_of_the_documented_make_up(monkeypatch):
    """Apps 3-8, GS radios at least half the apps (or unlimited), 2- and 3-radio relays."""
    calls = []
    monkeypatch.setattr(medium, "medium_document", lambda *key: calls.append(key) or {})
    assert len(medium.medium_documents(5)) == 32
    expected = [
        (5, apps, gs, radios)
        for apps in APP_COUNTS
        for gs, radios in itertools.product(gs_choices(apps), RELAY_RADIOS)
    ]
    assert calls == expected
    assert gs_choices(8) == (4, "unlimited") and gs_choices(3) == (2, 3, 4, "unlimited")


@pytest.mark.parametrize(("apps", "gs", "radios"), [(3, 2, 2), (3, "unlimited", 3), (4, 2, 3)])
def test_committed_files_are_what_the_generator_writes(apps, gs, radios):
    """Rebuilding an instance from its seed gives the committed file byte for byte."""
    document = medium_document(1, apps, gs, radios)
    path = FOLDER / f"{document['name']}.json"
    assert path.read_text() == dumps_json(document)


def test_manifest_lists_every_instance_and_the_command():
    """suite.json names the 32 files and the command that wrote them."""
    manifest = json.loads((FOLDER / "suite.json").read_text())
    assert manifest["command"] == "skyhaul generate medium --out instances/medium --seed 1"
    assert len(manifest["instances"]) == 32
    assert all((FOLDER / name).is_file() for name in manifest["instances"])


@pytest.mark.parametrize("name", ["medium-a3-gu-r3", "medium-a4-g2-r3"])
def test_two_step_reaches_lambda_1(name):
    """The filter's promise, checked through the verifier on two instances."""
    result = solve(read_instance(FOLDER / f"{name}.json"), "two-step", 1.0)
    assert result.feasible, result.message
    report = result.report
    assert report.feasible and report.lam >= 1 - 1e-6
