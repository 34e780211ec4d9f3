"""Broken instance files through the ``skyhaul`` command line, in a process of its own.

Every file in ``tests/data/broken/`` is ``instances/paper/exp1-near.json`` with exactly one
defect, named after it (the ``gs-*`` ones, and the applications beside or named after a second
GS, start from its two-GS form: ``ground_stations`` with GS and GS2). ``skyhaul solve`` must
reject each with exit code 2, nothing on stdout and exactly one line on stderr,
``<file name>: <field path>: <problem>`` (no field path for whole-file problems), never a
traceback.
"""

from __future__ import annotations

from pathlib import Path

import pytest

BROKEN = Path(__file__).resolve().parents[1] / "data" / "broken"
TIMEOUT_S = 60

# file name -> (field path, "" for whole-file problems; fragment of the problem text)
EXPECTED: dict[str, tuple[str, str]] = {
    # layer 1: the text of the file
    "invalid-json-syntax.json": ("", "invalid JSON at line 7 column 5"),
    "empty-file.json": ("", "the file is empty"),
    "not-utf8.json": ("", "not UTF-8 text (line"),
    "duplicate-json-key.json": ("", 'duplicate key "demand_mbps"'),
    "top-level-array.json": ("", "must be a JSON object, got array"),
    # layer 2: the schema
    "nan-demand.json": ("applications[0].demand_mbps", "must be a finite number, got NaN"),
    "infinity-coordinate.json": ("applications[0].x", "must be a finite number, got Infinity"),
    "negative-demand.json": ("applications[0].demand_mbps", "must be > 0"),
    "zero-demand.json": ("applications[1].demand_mbps", "must be > 0"),
    "demand-as-string.json": ("applications[0].demand_mbps", 'must be a number, got string "450"'),
    "boolean-demand.json": ("applications[0].demand_mbps", "must be a number, got boolean true"),
    "relay-radios-float.json": ("relays.radios", "must be an integer, got number 2.0"),
    "gs-radios-float.json": (
        "ground_station.radios",
        'must be a positive integer or "unlimited", got 2.0',
    ),
    "relay-radios-zero.json": ("relays.radios", "must be >= 1, got 0"),
    "relay-radios-huge.json": ("relays.radios", "must be <= 64, got 1000000000"),
    "negative-max-fleet.json": ("relays.max_fleet", "must be >= 0, got -1"),
    "unknown-top-level-key.json": ("solver", "unknown key (allowed: $schema, name, description"),
    "unknown-application-key.json": (
        "applications[1].colour",
        "unknown key (allowed: id, x, y, r, theta_deg, demand_mbps, direction)",
    ),
    "missing-name.json": ("name", "required field is missing"),
    "name-as-number.json": ("name", "must be a string, got number 1"),
    "empty-applications.json": ("applications", "must have at least 1 item(s), got 0"),
    "both-xy-and-polar.json": ("applications[1]", "not both"),
    "only-x-given.json": ("applications[0]", "give the position as x and y, or as r and theta_deg"),
    "unknown-direction.json": ("applications[0].direction", 'got "sideways"'),
    "negative-safety-distance.json": ("flight.safety_distance_m", "must be > 0"),
    "latitude-out-of-range.json": ("origin.lat", "must be <= 90"),
    # sane ranges (skyhaul_opt/limits.py, docs/formats.md)
    "application-x-null.json": ("applications[0].x", "must be a number, got null"),
    "name-of-spaces.json": ("name", "must contain a character other than spaces"),
    "bearing-1e308.json": ("applications[0].theta_deg", "must be <= 720, got 1e+308"),
    "distance-beyond-100-km.json": ("applications[0].r", "must be <= 100000, got 300000"),
    "offset-1e308.json": ("ground_station.offsets_deg[1]", "must be <= 720"),
    "ceiling-1e308.json": ("altitude.ceiling_m", "must be <= 1000"),
    "demand-1e308.json": ("applications[1].demand_mbps", "must be <= 100000"),
    "speed-of-sound.json": ("flight.horizontal_speed_mps", "must be <= 100, got 343"),
    "take-off-above-everest.json": ("origin.amsl_m", "must be <= 9000"),
    "huge-max-fleet.json": ("relays.max_fleet", "must be <= 10000"),
    "application-id-with-space.json": (
        "applications[0].id",
        'may only use letters, digits, _ and -, got "APP 1"',
    ),
    # layer 3: the typed instance
    "application-id-gs.json": ("applications[0].id", '"GS" is the ground station'),
    "duplicate-application-id.json": ("applications[1].id", 'duplicate id "APP1"'),
    "application-at-origin.json": ("applications[0]", "coincides with the ground station"),
    "application-inside-safety-distance.json": (
        "applications[0]",
        "from the ground station, closer than the safety distance 10 m",
    ),
    "applications-too-close.json": (
        "applications[1]",
        "from applications[0] (APP1), closer than the safety distance 10 m",
    ),
    "unknown-radio-profile.json": ("radio_profile", 'unknown radio profile "wap60g-typo"'),
    "profile-name-path-traversal.json": (
        "radio_profile",
        'unknown radio profile "../paper/exp1-near"',
    ),
    "missing-profile-file.json": ("radio_profile.file", "no such profile file"),
    "profile-file-is-a-directory.json": (
        "radio_profile.file",
        "is a directory, not a profile file",
    ),
    "inline-profile-cap-below-threshold.json": (
        "radio_profile.cap_mbps",
        "must be above threshold_mbps",
    ),
    "inline-profile-capacity-grows-with-distance.json": (
        "radio_profile.coefficients",
        "capacity must decrease with distance",
    ),
    "offsets-count-mismatch.json": ("relays.offsets_deg", "one offset per radio (2), got 3"),
    "unlimited-radios-with-offsets.json": (
        "ground_station.offsets_deg",
        'not allowed with "unlimited" radios',
    ),
    "duplicate-radio-offsets.json": ("ground_station.offsets_deg[1]", "point the same way"),
    "altitude-floor-above-ceiling.json": ("altitude.floor_m", "must be below ceiling_m"),
    "operating-altitude-above-ceiling.json": (
        "altitude.operating_m",
        "must lie between floor_m (30) and ceiling_m (120), got 130",
    ),
    # multi-GS instances (ground_stations)
    "gs-duplicate-id.json": ("ground_stations[1].id", 'duplicate id "GS"'),
    "gs-inside-another-safety-distance.json": (
        "ground_stations[1]",
        "7.81 m from ground_stations[0] (GS), closer than the safety distance 10 m",
    ),
    "gs-fixed-zero-radios.json": ("ground_stations[0].radios", "must lie between 1 and 64, got 0"),
    "gs-uplink-zero.json": ("ground_stations[1].uplink_mbps", "must be > 0, got 0"),
    "gs-uplink-negative.json": ("ground_stations[1].uplink_mbps", "must be > 0, got -5"),
    "application-beside-second-gs.json": (
        "applications[0]",
        "3.00 m from ground station GS2, closer than the safety distance 10 m",
    ),
    "application-id-of-a-gs.json": ("applications[0].id", '"GS2" is a ground station'),
    "gs-both-forms.json": ("ground_stations", "give ground_station or ground_stations, not both"),
    "gs-missing.json": ("ground_station", "missing (give ground_station or ground_stations)"),
    "gs-empty-list.json": ("ground_stations", "must have at least 1 item(s), got 0"),
    "gs-lat-lon-without-origin.json": (
        "ground_stations[1].lat",
        "a position in lat and lon needs the instance's origin",
    ),
}


def test_every_broken_file_is_in_the_table():
    """Each file in tests/data/broken/ has an expected error, and each table entry a file."""
    on_disk = {p.name for p in BROKEN.iterdir() if p.is_file()}
    assert sorted(on_disk - EXPECTED.keys()) == [], "broken files without an expected error"
    assert sorted(EXPECTED.keys() - on_disk) == [], "expected errors without a broken file"


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_broken_file_is_rejected_with_one_line(skyhaul, name: str):
    """``skyhaul solve`` rejects the file: exit 2, one line naming file, field and problem."""
    path, fragment = EXPECTED[name]
    result = skyhaul("solve", BROKEN / name, timeout=TIMEOUT_S)
    stderr = result.stderr
    assert "Traceback" not in stderr, stderr
    assert result.returncode == 2, stderr
    assert result.stdout == ""
    lines = stderr.splitlines()
    assert len(lines) == 1, stderr
    assert stderr == lines[0] + "\n", f"stray characters around the line: {stderr!r}"
    line = lines[0]
    assert line.strip(), "the error line is blank"
    prefix = f"{name}: {path}: " if path else f"{name}: "
    assert line.startswith(prefix), f"expected {prefix!r} at the start of {line!r}"
    problem = line.removeprefix(prefix)
    assert problem.strip(), f"no problem text in {line!r}"
    assert fragment in problem, f"expected {fragment!r} in {line!r}"
