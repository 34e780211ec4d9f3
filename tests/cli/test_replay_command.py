"""``skyhaul replay``: its files, its migrations equal ``skyhaul migrate``'s, its refusals.

exp3 is replayed once for the module (two-step and MinDrone, with mission export); the tests
read what it wrote.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from skyhaul_opt.adaptation.read import read_scenario
from skyhaul_opt.adaptation.world import instance_at, with_applications_at
from skyhaul_opt.configuration.files import read_solution, solution_document
from skyhaul_opt.configuration.model import Solution
from skyhaul_opt.fileio import dumps_json
from skyhaul_opt.instance import instance_document

ROOT = Path(__file__).resolve().parents[2]
EXP3 = ROOT / "instances" / "scenarios" / "exp3.json"


@pytest.fixture(scope="module")
def exp3_replay(skyhaul, tmp_path_factory):
    """exp3 replayed with two-step and MinDrone, missions exported: (result, folder)."""
    out = tmp_path_factory.mktemp("exp3")
    result = skyhaul(
        "replay",
        EXP3,
        "--method",
        "two-step",
        "--method",
        "min-drone",
        "--out",
        out,
        "--export-missions",
    )
    return result, out


def test_replay_writes_the_timeline_events_configurations_plans_and_picture(exp3_replay):
    """Exit 0; one timeline row per method and time, both methods in one CSV and one plot."""
    result, out = exp3_replay
    assert result.returncode == 0, result.stderr
    rows = list(csv.DictReader((out / "timeline.csv").open()))
    assert {r["method"] for r in rows} == {"two-step", "min-drone"}
    assert {"APP1_mbps", "APP2_mbps", "aggregate_mbps", "lambda", "event"} <= set(rows[0])
    events = json.loads((out / "events.json").read_text())
    assert set(events["methods"]) == {"two-step", "min-drone"}
    assert (out / "timeline.png").read_bytes()[:4] == b"\x89PNG"
    assert (out / "configurations" / "two-step-0.json").exists()
    assert "two-step" in result.stdout and "min-drone" in result.stdout


def test_the_replays_migration_is_the_one_skyhaul_migrate_plans(exp3_replay, skyhaul, tmp_path):
    """On exp3, ``skyhaul migrate`` on the same pair gives the same moves, layers, makespan.

    The pair is the configuration active when the loop acted (its applications where they were
    then) and the one it adopted (a chain repair by default; a full re-plan goes through the
    same planner); the instance is the scenario's at that time.
    """
    _, out = exp3_replay
    events = json.loads((out / "events.json").read_text())["methods"]["two-step"]
    replan = next(e for e in events if e["action"] in ("chain repair", "re-plan"))
    scenario = read_scenario(EXP3)
    instance = instance_at(scenario, replan["time_s"])
    k = replan["configuration"]
    old = read_solution(out / "configurations" / f"two-step-{k - 1}.json").configuration
    (tmp_path / "i.json").write_text(dumps_json(instance_document(instance)))
    old_document = solution_document(Solution(instance.name, with_applications_at(old, instance)))
    (tmp_path / "old.json").write_text(dumps_json(old_document))
    new = out / "configurations" / f"two-step-{k}.json"
    result = skyhaul(
        "migrate", tmp_path / "i.json", tmp_path / "old.json", new, "-o", tmp_path / "p.json"
    )
    assert result.returncode == 0, result.stderr
    theirs = json.loads((tmp_path / "p.json").read_text())
    ours = json.loads((out / "plans" / f"two-step-{k}.json").read_text())
    assert ours["vehicles"] == theirs["vehicles"] and ours["phases"] == theirs["phases"]
    assert replan["makespan_s"] == pytest.approx(ours["phases"][-1]["end_s"])
    assert (out / "missions" / f"two-step-{k}" / "missions.json").exists()


def test_a_bad_scenario_is_one_line_and_writes_nothing(skyhaul, tmp_path):
    """A track faster than the flight limit: one line naming the file and field, exit 2."""
    document = json.loads(EXP3.read_text())
    document["instance"] = str(ROOT / "instances" / "paper" / "exp3-before.json")
    document["tracks"]["APP1"][2]["t_s"] = 61
    bad = tmp_path / "fast.json"
    bad.write_text(json.dumps(document))
    result = skyhaul("replay", bad, "--out", tmp_path / "out")
    assert result.returncode == 2
    assert result.stderr.startswith("fast.json: tracks.APP1[2]")
    assert "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_export_missions_needs_an_origin_and_says_so_before_any_work(skyhaul, tmp_path):
    """exp1's instance has no geodetic origin: --export-missions is refused at once."""
    scenario = ROOT / "instances" / "scenarios" / "exp1.json"
    result = skyhaul("replay", scenario, "--out", tmp_path / "out", "--export-missions")
    assert result.returncode == 2
    assert result.stderr.startswith("exp1.json: instance.origin: mission export needs")
    assert not (tmp_path / "out").exists()


def test_a_target_that_cannot_be_written_is_refused_before_any_work(skyhaul, tmp_path):
    """timeline.png is a folder: exit 2 at once, and nothing is created or written."""
    out = tmp_path / "out"
    (out / "timeline.png").mkdir(parents=True)
    result = skyhaul("replay", EXP3, "--out", out, "--no-progress")
    assert result.returncode == 2 and "timeline.png" in result.stderr
    assert sorted(p.name for p in out.iterdir()) == ["timeline.png"]


def test_a_mission_target_that_cannot_be_written_leaves_the_folder_as_it_was(skyhaul, tmp_path):
    """A mission folder's manifest is a folder: exit 2 after the replay, nothing written."""
    out = tmp_path / "out"
    blocked = out / "missions" / "two-step-1" / "missions.json"
    blocked.mkdir(parents=True)
    result = skyhaul("replay", EXP3, "--out", out, "--export-missions", "--method", "two-step")
    assert result.returncode == 2 and "missions.json" in result.stderr
    assert sorted(p.name for p in out.iterdir()) == ["missions"]
