"""Reading scenario files: the three layers, the paper's exp1, the schema, one-line errors.

Every file in ``tests/data/broken_scenarios/`` is a valid scenario (exp1 with a demand change,
a retask, a failure, a battery and controller settings) with exactly one defect, named after
it and stated in its ``description``.
"""

from __future__ import annotations

import copy
import doctest
import json
import math
from pathlib import Path

import jsonschema
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from skyhaul_opt.adaptation import read as read_module
from skyhaul_opt.adaptation import scenario_file
from skyhaul_opt.adaptation.read import read_scenario, scenario_from_document
from skyhaul_opt.adaptation.scenario_file import scenario_json_schema
from skyhaul_opt.cli.flag_words import cli_message
from skyhaul_opt.errors import InputError
from skyhaul_opt.instance import read_instance

ROOT = Path(__file__).resolve().parents[2]
EXP1 = ROOT / "instances" / "scenarios" / "exp1.json"
NEAR = ROOT / "instances" / "paper" / "exp1-near.json"
BROKEN = ROOT / "tests" / "data" / "broken_scenarios"
SHIPPED_SCHEMA = ROOT / "docs" / "scenario.schema.json"

# file name -> (the file the error names, None: the broken file itself; field path, "" for
# whole-file problems; fragment of the problem text)
EXPECTED: dict[str, tuple[str | None, str, str]] = {
    # layer 1: the text
    "invalid-json-syntax.json": (None, "", "invalid JSON at line 4 column 1"),
    "top-level-array.json": (None, "", "must be a JSON object, got array"),
    # layer 2: the schema
    "unknown-top-level-key.json": (None, "colour", "unknown key (allowed: $schema, name,"),
    "missing-duration.json": (None, "duration_s", "required field is missing"),
    "zero-duration.json": (None, "duration_s", "must be > 0, got 0"),
    "duration-over-a-week.json": (None, "duration_s", "must be <= 604800, got 700000"),
    "name-of-spaces.json": (None, "name", "must contain a character other than spaces"),
    "instance-as-number.json": (
        None,
        "instance",
        "must be an instance file's path or an inline instance (object), got number 5",
    ),
    "waypoint-both-xy-and-polar.json": (None, "tracks.APP1[1]", "not both"),
    "waypoint-only-x.json": (
        None,
        "tracks.APP1[1]",
        "give the position as x_m and y_m, or as r_m and theta_deg",
    ),
    "waypoint-x-null.json": (None, "tracks.APP2[1].x_m", "must be a number, got null"),
    "unknown-waypoint-key.json": (None, "tracks.APP1[0].z_m", "unknown key"),
    "negative-waypoint-time.json": (None, "tracks.APP1[1].t_s", "must be >= 0, got -5"),
    "waypoint-beyond-100-km.json": (None, "tracks.APP1[2].r_m", "must be <= 100000, got 300000"),
    "empty-track.json": (None, "tracks.APP2", "must have at least 1 item(s), got 0"),
    "demand-as-string.json": (
        None,
        "demands[0].demand_mbps",
        'must be a number, got string "300"',
    ),
    "zero-demand.json": (None, "demands[1].demand_mbps", "must be > 0, got 0"),
    "demand-1e308.json": (None, "demands[0].demand_mbps", "must be <= 100000, got 1e+308"),
    "negative-battery-capacity.json": (None, "battery.capacity_min", "must be > 0, got -25"),
    "negative-flight-drain.json": (None, "battery.flight_drain_per_m", "must be >= 0"),
    "fractional-spares.json": (None, "battery.spares", "must be an integer, got number 1.5"),
    "negative-spares.json": (None, "battery.spares", "must be >= 0, got -1"),
    "failure-without-uav.json": (None, "failures[0].uav", "required field is missing"),
    # layer 3: the instance
    "missing-instance-file.json": (None, "instance", "no such instance file: nowhere.json"),
    "instance-is-a-directory.json": (None, "instance", "is a directory, not an instance file"),
    "broken-instance-file.json": (
        "negative-demand.json",
        "applications[0].demand_mbps",
        "must be > 0, got -5",
    ),
    "inline-instance-negative-demand.json": (
        None,
        "instance.applications[1].demand_mbps",
        "must be > 0, got -5",
    ),
    # layer 3: the tracks
    "track-faster-than-flight-limit.json": (
        None,
        "tracks.APP1[2]",
        "the leg from waypoint 1 flies at 10.5 m/s, faster than the instance's horizontal"
        " speed 5 m/s",
    ),
    "track-times-not-increasing.json": (
        None,
        "tracks.APP1[2].t_s",
        "must be after the previous waypoint's t_s (120), got 120",
    ),
    "track-starts-after-zero.json": (
        None,
        "tracks.APP2[0].t_s",
        "the first waypoint must be at 0 (the instance fixes the start), got 5",
    ),
    "track-start-not-at-instance-position.json": (
        None,
        "tracks.APP1[0]",
        "must be where the instance puts APP1, (0.000, 150.000), got (0.000, 160.000)",
    ),
    "waypoint-after-duration.json": (
        None,
        "tracks.APP2[2].t_s",
        "must be <= duration_s (360), got 400",
    ),
    "waypoint-inside-safety-distance.json": (
        None,
        "tracks.APP1[2]",
        "5.00 m from the ground station, closer than the safety distance 10 m",
    ),
    "leg-through-the-ground-station.json": (
        None,
        "tracks.APP1[2]",
        "the leg from waypoint 1 passes 0.00 m from the ground station",
    ),
    "track-of-unknown-application.json": (
        None,
        "tracks.APP9",
        'unknown application "APP9" (the instance has APP1, APP2)',
    ),
    # layer 3: the events
    "demands-out-of-order.json": (
        None,
        "demands[1].t_s",
        "must not be before demands[0].t_s (200), got 150",
    ),
    "failure-after-duration.json": (None, "failures[0].t_s", "must be <= duration_s (360)"),
    "demand-for-unknown-application.json": (
        None,
        "demands[0].app",
        'unknown application "APP3"',
    ),
    "retask-without-track.json": (None, "retasks[0].app", "APP2 has no track"),
    "retask-after-the-last-move.json": (
        None,
        "retasks[0].app",
        "APP2's track does not move after the retask's t_s 170",
    ),
    "failure-of-an-application.json": (
        None,
        "failures[0].uav",
        'must be a relay id (R1, R2, ...), got "APP1"',
    ),
    "failure-of-the-ground-station.json": (None, "failures[0].uav", 'got "GS"'),
    # layer 3: the controller's parameters
    "controller-th-a-above-1.json": (None, "controller.th_a", "must be <= 1, got 1.5"),
    "controller-unknown-parameter.json": (
        None,
        "controller.speed_mps",
        "is not a parameter of ControllerParams (accepted: th_a,",
    ),
    "controller-unknown-method.json": (None, "controller.method", "got 'magic'"),
    "controller-negative-debounce.json": (None, "controller.debounce_s", "must be >= 0, got -1"),
}


def _exp1_document() -> dict:
    return json.loads(EXP1.read_text())


def _bearing_and_radius(xy: tuple[float, float]) -> tuple[float, float]:
    x, y = xy
    return math.degrees(math.atan2(y, x)), math.hypot(x, y)


def test_exp1_reads_and_its_apps_move_out_keeping_their_bearings():
    """exp1: both apps at 150 m (90, 78 deg) until 120 s, at 360 m from 162 s, 5 m/s between."""
    scenario = read_scenario(EXP1)
    assert scenario.name == "exp1" and scenario.source == "exp1.json"
    assert scenario.duration_s == 360.0
    assert scenario.controller.th_a == 0.75
    assert (scenario.demands, scenario.retasks, scenario.failures) == ((), (), ())
    assert scenario.battery is None
    for app, bearing in (("APP1", 90.0), ("APP2", 78.0)):
        track = scenario.tracks[app]
        for t_s, radius in ((0, 150), (60, 150), (120, 150), (141, 255), (162, 360), (360, 360)):
            theta, r = _bearing_and_radius(track.position(t_s))
            assert r == pytest.approx(radius, abs=1e-9), (app, t_s)
            assert theta == pytest.approx(bearing, abs=1e-9), (app, t_s)
        assert track.top_speed() == pytest.approx(5.0)  # exactly the instance's limit
        assert not track.moving(162, 360) and track.moving(120, 162)
    assert "800 Mbps" in scenario.description and "400 Mbps" in scenario.description


def test_exp1_base_instance_is_exp1_near_and_the_tracks_start_there():
    """The scenario's instance is exp1-near as read; each track starts at its exact position."""
    scenario = read_scenario(EXP1)
    assert scenario.instance == read_instance(NEAR)
    for app in scenario.instance.applications:
        assert scenario.tracks[app.id].position(0) == (app.x, app.y)


def test_inline_instance_and_dict_source_read_like_the_path():
    """An inline instance document gives the same scenario as the path to that file."""
    document = _exp1_document()
    document["instance"] = json.loads(NEAR.read_text())
    inline = scenario_from_document(document, source="exp1.json")
    assert inline == read_scenario(EXP1)
    document["instance"] = "instances/paper/exp1-near.json"  # a dict's paths: from the cwd
    assert read_scenario(document).instance == inline.instance


def test_relay_ids_follow_the_instance_naming():
    """With an application named R1, relays are RR1, RR2, ...: a failure must name those."""
    document = _exp1_document()
    instance = json.loads(NEAR.read_text())
    instance["applications"][0]["id"] = "R1"
    document["instance"] = instance
    document["tracks"] = {"R1": document["tracks"].pop("APP1")}
    document["failures"] = [{"t_s": 200, "uav": "RR2"}]
    assert read_scenario(document).failures[0].uav == "RR2"
    document["failures"] = [{"t_s": 200, "uav": "R1"}]
    with pytest.raises(InputError, match=r"failures\[0\]\.uav: must be a relay id \(RR1, RR2"):
        read_scenario(document)


def test_shipped_schema_is_the_generated_one_and_accepts_exp1(skyhaul):
    """docs/scenario.schema.json equals `skyhaul schema scenario`'s output and accepts exp1."""
    shipped = json.loads(SHIPPED_SCHEMA.read_text())
    assert shipped == json.loads(json.dumps(scenario_json_schema()))
    result = skyhaul("schema", "scenario")
    assert result.returncode == 0, result.stderr
    assert result.stdout == SHIPPED_SCHEMA.read_text()
    jsonschema.Draft202012Validator.check_schema(shipped)
    validator = jsonschema.Draft202012Validator(shipped)
    validator.validate(_exp1_document())
    inline = _exp1_document()
    inline["instance"] = json.loads(NEAR.read_text())
    validator.validate(inline)


@pytest.mark.parametrize(
    "mutate",
    [
        lambda d: d.update(colour="red"),
        lambda d: d.update(duration_s=-1),
        lambda d: d.update(instance=5),
        lambda d: d["tracks"]["APP1"][1].update(x_m=0.0, y_m=150.0),  # both position forms
        lambda d: d["tracks"]["APP1"][1].pop("r_m"),  # half a position
        lambda d: d["tracks"]["APP1"].clear(),
        lambda d: d.update(battery={"capacity_min": -25}),
        lambda d: d.update(demands=[{"t_s": 10, "app": "APP1", "demand_mbps": 0}]),
        lambda d: d.update(controller={"th_a": 1.5}),
        lambda d: d.update(controller={"speed_mps": 3}),
        lambda d: d.update(controller={"method": "magic"}),
    ],
)
def test_schema_rejects_what_the_reader_rejects(mutate):
    """Unknown keys, bad ranges, bad positions and controller values fail the schema too."""
    document = _exp1_document()
    mutate(document)
    validator = jsonschema.Draft202012Validator(json.loads(SHIPPED_SCHEMA.read_text()))
    with pytest.raises(jsonschema.ValidationError):
        validator.validate(document)
    with pytest.raises(InputError):
        scenario_from_document(document, "x.json", EXP1.parent)


def test_every_broken_file_is_in_the_table():
    """Each file in tests/data/broken_scenarios/ has an expected error, and each entry a file."""
    on_disk = {p.name for p in BROKEN.iterdir() if p.is_file()}
    assert sorted(on_disk - EXPECTED.keys()) == [], "broken files without an expected error"
    assert sorted(EXPECTED.keys() - on_disk) == [], "expected errors without a broken file"


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_broken_scenario_gives_one_line_naming_file_field_and_problem(name):
    """read_scenario refuses the file with one line ``file: path: problem`` (exit code 2).

    The line is what the command line prints (``cli_message``), so a command reading
    scenarios shows it as it is.
    """
    source, path, fragment = EXPECTED[name]
    with pytest.raises(InputError) as caught:
        read_scenario(BROKEN / name)
    error = caught.value
    assert error.exit_code == 2
    line = cli_message(error, {})
    assert line == str(error) and "\n" not in line
    expected_source = source or name
    prefix = f"{expected_source}: {path}: " if path else f"{expected_source}: "
    assert line.startswith(prefix), f"expected {prefix!r} at the start of {line!r}"
    assert fragment in line.removeprefix(prefix), f"expected {fragment!r} in {line!r}"


def test_the_format_example_in_the_docs_reads():
    """The JSON example of docs/formats.md's "Scenario files" section is a valid scenario."""
    section = (ROOT / "docs" / "formats.md").read_text().split("## Scenario files")[1]
    example = section.split("```json\n")[1].split("```")[0]
    scenario = scenario_from_document(json.loads(example), "example.json", EXP1.parent)
    assert scenario.battery is not None and scenario.battery.spares == 2
    assert scenario.controller.debounce_s == 10


@pytest.mark.parametrize(
    "entry",
    [
        read_module.read_scenario,
        read_module.scenario_from_document,
        scenario_file.scenario_json_schema,
    ],
)
def test_the_examples_run(entry, monkeypatch):
    """The Examples of the reader's public functions run as written, from the repository root."""
    monkeypatch.chdir(ROOT)
    tests = doctest.DocTestFinder(recurse=False).find(entry, entry.__name__, globs={})
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for test in tests:
        runner.run(test)
    outcome = runner.summarize(verbose=False)
    assert outcome.attempted >= 2 and outcome.failed == 0


# A leg between two points of this sector, at least 50 m out, stays at least 25 m from the GS
# (cos 60 deg * 50): clear of the 10 m safety distance, so every drawn track is valid.
_legs = st.lists(
    st.tuples(
        st.floats(50.0, 2_000.0),  # r, m
        st.floats(30.0, 150.0),  # bearing, deg
        st.floats(1.0, 3.0),  # slowness: the leg's time over the least the speed limit allows
        st.floats(0.0, 30.0),  # hover before the leg, s
        st.booleans(),  # written as x/y rather than r/theta
    ),
    min_size=1,
    max_size=8,
)


@given(_legs)
@settings(max_examples=60, deadline=None)
def test_valid_tracks_read_back_with_their_positions(legs):
    """Random tracks within the speed limit read back with the same waypoints, exactly."""
    document = _exp1_document()
    waypoints = [{"t_s": 0, "r_m": 150, "theta_deg": 90}]  # where exp1-near puts APP1
    expected = [(0.0, *_xy(150, 90))]
    t, here = 0.0, _xy(150, 90)
    for r, bearing, slowness, hover, cartesian in legs:
        there = _xy(r, bearing)
        t += hover + max(math.dist(here, there) / 5.0 * slowness, 0.1)
        point = (
            {"x_m": there[0], "y_m": there[1]} if cartesian else {"r_m": r, "theta_deg": bearing}
        )
        waypoints.append({"t_s": t, **point})
        expected.append((t, *there))
        here = there
    document["tracks"] = {"APP1": waypoints}
    document["duration_s"] = t + 60
    track = scenario_from_document(copy.deepcopy(document), "x.json", EXP1.parent).tracks["APP1"]
    assert [(w.t_s, w.x, w.y) for w in track.waypoints] == expected
    assert track.top_speed() <= 5.0 * (1 + 1e-9)


def _xy(r: float, bearing_deg: float) -> tuple[float, float]:
    theta = math.radians(bearing_deg)
    return r * math.cos(theta), r * math.sin(theta)
