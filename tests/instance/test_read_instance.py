"""Reading instances: the three layers, conversions, sessions, profiles, schema, pre-check."""

from __future__ import annotations

import json
import math
from pathlib import Path

import jsonschema
import pytest

from skyhaul_opt.errors import InfeasibleInstanceError, InputError
from skyhaul_opt.instance import (
    check_sessions_feasible,
    infeasible_sessions,
    instance_document,
    instance_from_document,
    instance_json_schema,
    read_instance,
    write_instance,
)

ROOT = Path(__file__).resolve().parents[2]


def test_paper_instances_load_with_the_field_payloads(paper_instances):
    """Five field experiments: 2-radio back-to-back GS and relay, 450 Mbps apps at 60 m."""
    assert set(paper_instances) == {"exp1-near", "exp1-far", "exp2", "exp3-before", "exp3-after"}
    for instance in paper_instances.values():
        assert instance.ground_station.offsets == pytest.approx((0.0, math.pi))
        assert instance.relay_radios.offsets == pytest.approx((0.0, math.pi))
        assert [a.demand for a in instance.applications] == [450.0, 450.0]
        assert instance.altitude.operating == 60.0
    near = paper_instances["exp1-near"]
    assert [round(a.radius, 9) for a in near.applications] == [150.0, 150.0]
    assert [round(math.degrees(a.theta), 9) for a in near.applications] == [90.0, 78.0]


def test_polar_and_cartesian_positions_agree(base_document):
    """r/theta_deg converts to x/y (x east, y north)."""
    base_document["applications"][0] = {"id": "A", "x": 0.0, "y": 150.0, "demand_mbps": 450}
    instance = instance_from_document(base_document)
    assert instance.applications[0].theta == pytest.approx(math.pi / 2)
    polar = read_instance(ROOT / "instances/paper/exp1-near.json")  # r = 150, theta = 90
    assert polar.applications[0].x == pytest.approx(0.0, abs=1e-12)
    assert polar.applications[0].y == pytest.approx(150.0)


def test_directions_give_sessions_with_sources_and_sinks(base_document):
    """'both' makes two sessions APP:up and APP:down; downstream flows from the GS."""
    base_document["applications"][0]["direction"] = "both"
    base_document["applications"][1]["direction"] = "downstream"
    instance = instance_from_document(base_document)
    ids = [(s.id, s.source, s.sink) for s in instance.sessions]
    assert ids == [("APP1:up", "APP1", "GS"), ("APP1:down", "GS", "APP1"), ("APP2", "GS", "APP2")]
    assert instance.app_load("APP1") == 900.0


def test_defaults_fill_optional_sections(base_document):
    """Altitude and flight default to 60/14/20/120 m, 2 m error, and 5 m/s, 2 m/s, 10 m.

    The default layer spacing is the safety distance plus twice the altitude error.
    """
    del base_document["altitude"], base_document["flight"]
    instance = instance_from_document(base_document)
    band = instance.altitude
    assert (band.operating, band.layer_spacing, band.floor, band.ceiling) == (60, 14, 20, 120)
    assert band.error == 2.0
    assert instance.flight.safety_distance == 10.0
    assert instance.max_relays is None and instance.origin is None


def test_inline_profile_and_profile_file_reference(base_document, tmp_path, profile):
    """A profile can be inline coefficients or a file next to the instance."""
    coefficients = {k: getattr(profile, k) for k in "abcdef"}
    base_document["radio_profile"] = {"coefficients": coefficients, "threshold_mbps": 150.0}
    inline = instance_from_document(base_document)
    assert inline.profile.threshold == 150.0 and inline.profile.a == profile.a
    (tmp_path / "radio.json").write_text(json.dumps({"name": "mine", "coefficients": coefficients}))
    base_document["radio_profile"] = {"file": "radio.json"}
    (tmp_path / "inst.json").write_text(json.dumps(base_document))
    assert read_instance(tmp_path / "inst.json").profile.name == "mine"
    base_document["radio_profile"] = {"file": "missing.json"}
    with pytest.raises(InputError, match=r"radio_profile\.file: no such profile file"):
        instance_from_document(base_document)


def test_unlimited_ground_station(base_document):
    """'unlimited' GS radios: no offsets, every link gets its own radio."""
    base_document["ground_station"] = {"radios": "unlimited"}
    assert instance_from_document(base_document).ground_station.unlimited


def test_errors_name_the_source_and_field(base_document):
    """Validation errors carry the file name, the field path and the value."""
    base_document["applications"][1]["demand_mbps"] = -5
    with pytest.raises(InputError) as caught:
        instance_from_document(base_document, source="exp.json")
    assert str(caught.value) == "exp.json: applications[1].demand_mbps: must be > 0, got -5"


def test_document_round_trip_gives_an_equal_instance(paper_instances, tmp_path):
    """instance_document / write_instance read back to equal instances."""
    for instance in paper_instances.values():
        assert instance_from_document(instance_document(instance)) == instance
        write_instance(instance, tmp_path / "x.json")
        assert read_instance(tmp_path / "x.json") == instance


def test_shipped_schema_is_the_generated_one_and_accepts_the_instances():
    """docs/instance.schema.json is up to date, valid, and accepts every bundled instance.

    Suite manifests (``suite.json``) and radio profiles are not instances.
    """
    shipped = json.loads((ROOT / "docs/instance.schema.json").read_text())
    assert shipped == json.loads(json.dumps(instance_json_schema()))
    jsonschema.Draft202012Validator.check_schema(shipped)
    # one validator for all files: jsonschema.validate() would check the schema again per file
    validator = jsonschema.Draft202012Validator(shipped)
    checked = 0
    for path in sorted((ROOT / "instances").rglob("*.json")):
        if path.parent.name in ("radios", "scenarios") or path.name == "suite.json":
            continue
        validator.validate(json.loads(path.read_text()))
        checked += 1
    assert checked >= 5 + 48 + 420


def test_schema_rejects_what_the_reader_rejects(base_document):
    """Unknown keys, wrong types and bad demands fail the JSON Schema too."""
    schema = instance_json_schema()
    for mutate in (
        lambda d: d.update(colour="red"),
        lambda d: d["applications"][0].update(demand_mbps=-1),
        lambda d: d["applications"][0].update(demand_mbps="450"),
        lambda d: d["ground_station"].update(radios=0),
        lambda d: d.update(applications=[]),
    ):
        document = json.loads(json.dumps(base_document))
        mutate(document)
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(document, schema)
        with pytest.raises(InputError):
            instance_from_document(document)


def test_infeasible_sessions_are_named_before_any_solver(base_document):
    """A demand above the best link capacity (1000 Mbps) is reported by session id."""
    base_document["applications"][1]["demand_mbps"] = 1200
    instance = instance_from_document(base_document, source="hot.json")
    assert [sid for sid, _ in infeasible_sessions(instance)] == ["APP2"]
    with pytest.raises(
        InfeasibleInstanceError, match=r"hot.json: infeasible: session APP2: demand 1200"
    ):
        check_sessions_feasible(instance)


def test_an_application_radio_shared_by_two_sessions_is_checked(base_document):
    """Two 600 Mbps sessions on one app radio exceed 1000 Mbps: both sessions are named."""
    base_document["applications"][0].update(direction="both", demand_mbps=600)
    instance = instance_from_document(base_document)
    assert [sid for sid, _ in infeasible_sessions(instance)] == ["APP1:up", "APP1:down"]
    base_document["applications"][0].update(demand_mbps=500)
    assert infeasible_sessions(instance_from_document(base_document)) == []
