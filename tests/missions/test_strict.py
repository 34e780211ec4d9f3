"""The strict mission-file reader: good files pass, and each broken file fails for its defect.

The broken files in ``tests/data/missions/broken/`` are named after their defect; each is the
good exported file with that one defect. pymavlink's loader accepts some of them, which is why
the exporter does not rely on it alone.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from pymavlink import mavwp

from skyhaul_opt.missions.strict import PX4, MissionFileError, parse_plan, parse_wpl

DATA = Path(__file__).resolve().parents[1] / "data" / "missions"
BROKEN = DATA / "broken"
EXPECTED = {
    "spaces-instead-of-tabs.waypoints": "TAB-separated fields",
    "frame-written-as-float.waypoints": "plain integer, got '3.0'",
    "eleven-fields.waypoints": "11 TAB-separated fields, expected 12",
    "nan-param.waypoints": "finite decimal number, got 'nan'",
    "no-home-row.waypoints": "row 0 must be the home position",
    "blank-line.waypoints": "blank line",
    "no-final-newline.waypoints": "no final newline",
    "crlf-line-endings.waypoints": "carriage return",
    "header-not-110.waypoints": "must be exactly 'QGC WPL 110'",
    "waypoint-in-frame-2.waypoints": "command 16 needs frame 3",
    "hold-under-one-second.waypoints": "waypoint hold 0.0 s",
    "unknown-command.waypoints": "command 31337 is not one MISSIONS.md lists",
    "seq-gap.waypoints": "seq 7, expected 4",
    "takeoff-not-first.waypoints": "first item must be NAV_TAKEOFF",
    "missing-rally-points.plan": "missing key 'rallyPoints'",
    "missing-geofence.plan": "missing key 'geoFence'",
    "nan-literal.plan": "NaN is not JSON",
    "px4-condition-yaw.plan": "CONDITION_YAW (115): PX4 rejects the whole upload",
    "px4-absolute-nav-delay.plan": "PX4 supports only relative delays",
    "waypoint-in-frame-2.plan": "command 16 needs frame 3",
    "do-jump-id-gap.plan": "doJumpId must be 3",
    "six-params.plan": "params must be 7 numbers or null",
    "unknown-firmware-type.plan": "3 or 12, got 0",
    "altitude-mode-amsl.plan": "must be 1 (relative)",
    "takeoff-in-frame-0.plan": "command 22 needs frame 3",
    "wrong-file-type.plan": "fileType: must be 'Plan'",
}


def read(path: Path):
    """Parse a file with the reader its suffix calls for."""
    text = path.read_bytes().decode()
    if path.suffix == ".waypoints":
        return parse_wpl(text, path.name)
    return parse_plan(text, path.name)


def test_every_broken_file_is_listed_with_its_defect():
    """The table above covers exactly the files on disk (a new file needs its expectation)."""
    assert sorted(p.name for p in BROKEN.iterdir()) == sorted(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_broken_file_fails_for_its_defect(name):
    """The reader rejects the file with a one-line message naming its defect and the file."""
    with pytest.raises(MissionFileError) as caught:
        read(BROKEN / name)
    message = str(caught.value)
    assert EXPECTED[name] in message
    assert message.startswith(name) and "\n" not in message


@pytest.mark.parametrize("name", sorted(p.name for p in DATA.glob("good-*")))
def test_good_files_pass(name):
    """The exported files these defects were made from pass."""
    items = read(DATA / name)
    assert items


def test_wpl_is_refused_for_px4():
    """PX4 has no home slot: a WPL file cannot be checked (or exported) for it."""
    text = (DATA / "good-ardupilot-utc.waypoints").read_text()
    with pytest.raises(MissionFileError, match="PX4 has no home row"):
        parse_wpl(text, "x.waypoints", firmware=PX4)


@pytest.mark.parametrize("name", ["spaces-instead-of-tabs", "hold-under-one-second", "seq-gap"])
def test_pymavlink_alone_would_let_these_defects_through(name, tmp_path):
    """MAVWPLoader splits on any whitespace and checks no rule: it loads these broken files."""
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(BROKEN / f"{name}.waypoints")) > 0
