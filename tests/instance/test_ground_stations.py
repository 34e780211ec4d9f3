"""Ground-station sites: the single form keeps its meaning, the list form reads and round-trips.

Broken multi-GS files (duplicate ids, a GS inside another's safety distance, zero radios, a
non-positive uplink, ...) are in ``tests/data/broken/gs-*.json`` and go through the command
line in ``tests/cli/test_broken_instances.py``.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest

from skyhaul_opt.errors import InputError
from skyhaul_opt.instance import read_instance
from skyhaul_opt.instance.build import instance_from_document
from skyhaul_opt.instance.document import instance_document
from skyhaul_opt.instance.geodesy import LocalFrame
from skyhaul_opt.instance.model import GS_ID, GroundStationSite, RadioLayout
from skyhaul_opt.instance.schema import instance_json_schema
from skyhaul_opt.instance.single_gs import require_single_gs

ROOT = Path(__file__).resolve().parents[2]
TWO_CLUSTERS = ROOT / "instances" / "multi-gs" / "two-clusters.json"


def two_gs(base_document):
    """exp1-near with its GS as the first of two sites, the second a 1 Gbps candidate."""
    document = copy.deepcopy(base_document)
    layout = document.pop("ground_station")
    document["ground_stations"] = [
        {"id": "GS", "x": 0, "y": 0, **layout, "fixed": True},
        {"id": "GS2", "x": 400, "y": 0, "radios": 3, "uplink_mbps": 1000},
    ]
    return document


def test_every_bundled_single_gs_instance_is_one_fixed_gs_at_the_origin():
    """The single form means one fixed GS "GS" at the origin, with ground_station's radios."""
    checked = 0
    for path in sorted((ROOT / "instances").glob("*/*.json")):
        multi = ("multi-gs", "small-multi", "paradise-multi")
        if path.parent.name in ("radios", "scenarios", *multi) or path.name == "suite.json":
            continue
        instance = read_instance(path)
        assert not instance.multi_gs and instance.ground_stations == ()
        (site,) = instance.sites
        assert (site.id, site.x, site.y, site.uplink, site.fixed) == (GS_ID, 0.0, 0.0, None, True)
        assert site.radios is instance.ground_station
        checked += 1
    assert checked >= 5 + 48 + 420


def test_the_list_form_reads_positions_radios_uplinks_and_candidates(base_document):
    """Sites keep their order, positions, layouts and uplinks; ``fixed`` defaults to false."""
    instance = instance_from_document(two_gs(base_document))
    assert instance.multi_gs
    first, second = instance.sites
    assert (first.id, first.fixed, first.uplink) == ("GS", True, None)
    assert first.radios == RadioLayout((0.0, np.pi))
    assert (second.id, second.x, second.y, second.fixed) == ("GS2", 400.0, 0.0, False)
    assert second.radios == RadioLayout.equally_spaced(3) and second.uplink == 1000.0
    assert instance.site_index["GS2"] is second
    assert instance.ground_station == first.radios  # the first site's layout


def test_a_site_given_in_lat_lon_lands_where_the_local_frame_puts_it(base_document):
    """lat/lon sites go through the instance's azimuthal equidistant frame (to 1 mm)."""
    document = two_gs(base_document)
    document["origin"] = {"lat": 40.3573, "lon": -74.6672, "amsl_m": 30.0}
    frame = LocalFrame(instance_from_document(document).origin)
    lat, lon = frame.to_geodetic(1234.5, -678.9)
    document["ground_stations"][1] = {
        "id": "GS2",
        "lat": float(lat),
        "lon": float(lon),
        "radios": 2,
    }
    site = instance_from_document(document).site_index["GS2"]
    assert site.x == pytest.approx(1234.5, abs=1e-3) and site.y == pytest.approx(-678.9, abs=1e-3)


def test_a_multi_gs_instance_writes_and_reads_back_equal(base_document):
    """instance_document writes ``ground_stations``; reading it gives an equal instance."""
    instance = instance_from_document(two_gs(base_document))
    document = instance_document(instance)
    assert "ground_station" not in document and len(document["ground_stations"]) == 2
    assert instance_from_document(document) == instance
    single = instance_from_document(base_document)
    assert "ground_stations" not in instance_document(single)


def test_the_schema_accepts_one_form_only(base_document):
    """JSON Schema: either ground_station or ground_stations, never both, never neither."""
    validator = jsonschema.Draft202012Validator(instance_json_schema())
    validator.validate(base_document)
    validator.validate(two_gs(base_document))
    validator.validate(json.loads(TWO_CLUSTERS.read_text()))
    both = two_gs(base_document) | {"ground_station": base_document["ground_station"]}
    neither = {k: v for k, v in base_document.items() if k != "ground_station"}
    for document in (both, neither):
        with pytest.raises(jsonschema.ValidationError):
            validator.validate(document)
        with pytest.raises(InputError):
            instance_from_document(document)


def test_applications_keep_the_safety_distance_from_every_site(base_document):
    """An application 5 m from the second site is refused, naming that site."""
    document = two_gs(base_document)
    document["applications"][0] = {"id": "APP1", "x": 405, "y": 0, "demand_mbps": 450}
    with pytest.raises(InputError, match=r"applications\[0\]: 5.00 m from ground station GS2"):
        instance_from_document(document)


def test_what_plans_for_one_gs_refuses_a_multi_gs_instance_in_one_line():
    """require_single_gs: InputError on ``ground_stations`` naming what refused and the sites."""
    instance = read_instance(TWO_CLUSTERS)
    with pytest.raises(InputError) as caught:
        require_single_gs(instance, "the migration planner")
    message = str(caught.value)
    assert caught.value.path == "ground_stations" and "\n" not in message
    assert "the migration planner plans for one ground station" in message
    assert "(2 sites here)" in message
    require_single_gs(read_instance(ROOT / "instances/paper/exp1-near.json"), "anything")


def test_a_site_is_a_plain_value():
    """GroundStationSite compares by value and gives its position as an array."""
    site = GroundStationSite("G", 3.0, 4.0, RadioLayout.equally_spaced(2), 500.0, False)
    assert site == GroundStationSite("G", 3.0, 4.0, RadioLayout.equally_spaced(2), 500.0, False)
    assert site.position.tolist() == [3.0, 4.0]
