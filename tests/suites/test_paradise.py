"""The ``paradise`` suite: 420 deterministic instances on 14 synthetic zones of a 6 x 8 km box."""

from __future__ import annotations

import dataclasses
import itertools
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from skyhaul_opt.capacity import load_bundled_profile
from skyhaul_opt.errors import InputError
from skyhaul_opt.fileio import dumps_json
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.suites import SUITES, generate_suite, write_suite
from skyhaul_opt.suites import paradise as paradise_module
from skyhaul_opt.suites.paradise import (
    BOX_M,
    RASTER_M,
    SIZES,
    SUITE_RULES,
    TOPOLOGIES,
    ZONES,
    GsRadios,
    make_zones,
    paradise_document,
    paradise_documents,
    parse_gs_radios,
)

NAME = re.compile(r"paradise-z(\d\d)-t(\d\d)-a(\d\d)")
COLUMNS = round(BOX_M[0] / RASTER_M)
ROWS = round(BOX_M[1] / RASTER_M)


@pytest.fixture(scope="module")
def zones():
    """The zones of seed 1."""
    return make_zones(1)


@pytest.fixture(scope="module")
def documents():
    """All 420 documents of seed 1 (about 1.5 s)."""
    return paradise_documents(1)


def parse(document) -> tuple[int, int, int]:
    """(zone index from 0, topology index from 0, size) from the instance name."""
    zone, topology, size = map(int, NAME.fullmatch(document["name"]).groups())
    return zone - 1, topology - 1, size


def test_the_suite_is_420_instances_3_sizes_x_14_zones_x_10_topologies(documents):
    """420 uniquely named instances, every (size, zone, topology) once, in that order."""
    assert len(documents) == 420 == len(SIZES) * ZONES * TOPOLOGIES
    assert SIZES == (5, 10, 20) and ZONES == 14 and TOPOLOGIES == 10
    keys = [parse(d) for d in documents]
    expected = [(z, t, s) for s in SIZES for z in range(ZONES) for t in range(TOPOLOGIES)]
    assert keys == expected
    assert len({d["name"] for d in documents}) == 420


def test_same_seed_gives_identical_documents(documents):
    """paradise_documents(1) again: the same JSON, byte for byte, for every instance."""
    again = paradise_documents(1)
    assert [json.dumps(d, sort_keys=True) for d in again] == [
        json.dumps(d, sort_keys=True) for d in documents
    ]


def test_a_different_seed_gives_different_zones_and_documents(zones, documents):
    """Seed 2 draws other zones, and other applications for the same (zone, topology, size)."""
    other = make_zones(2)
    assert not np.allclose(other.centroids, zones.centroids)
    for index in (0, 57, 211, 419):
        zone, topology, size = parse(documents[index])
        moved = paradise_document(2, other, zone, topology, size)
        assert moved["name"] == documents[index]["name"]
        assert moved["applications"] != documents[index]["applications"]


def test_single_documents_match_the_suite(zones, documents):
    """paradise_document for one (zone, topology, size) is the suite's instance (own stream)."""
    for index in (3, 150, 400):
        zone, topology, size = parse(documents[index])
        assert paradise_document(1, zones, zone, topology, size) == documents[index]


def test_the_zones_tile_the_6_by_8_km_box(zones):
    """14 non-empty zones on a 10 m raster of the box; their areas sum to 48 km^2."""
    assert zones.cells.shape == (COLUMNS * ROWS, 2) and zones.label.shape == (COLUMNS * ROWS,)
    assert zones.cells.min(axis=0).tolist() == [RASTER_M / 2, RASTER_M / 2]
    assert zones.cells.max(axis=0).tolist() == [BOX_M[0] - RASTER_M / 2, BOX_M[1] - RASTER_M / 2]
    assert set(np.unique(zones.label).tolist()) == set(range(ZONES))
    areas = [zones.area_km2(z) for z in range(ZONES)]
    assert math.isclose(sum(areas), 48.0, rel_tol=1e-12)
    assert min(areas) > 0.5  # Lloyd iterations make the cells compact, none tiny


def test_every_centroid_lies_inside_its_zone(zones):
    """A zone's centroid is nearest its own generator and sits in a raster cell of the zone."""
    assert zones.centroids.shape == (ZONES, 2) and zones.generators.shape == (ZONES, 2)
    assert cKDTree(zones.generators).query(zones.centroids)[1].tolist() == list(range(ZONES))
    for zone, (cx, cy) in enumerate(zones.centroids):
        assert 0 < cx < BOX_M[0] and 0 < cy < BOX_M[1]
        assert zones.label[int(cy // RASTER_M) * COLUMNS + int(cx // RASTER_M)] == zone


def test_zone_sizes_are_as_documented(zones):
    """instances/README.md: zones cover 2.5-4.8 km^2 and reach 1.2-1.7 km from the centroid."""
    for zone in range(ZONES):
        assert 2.45 <= zones.area_km2(zone) < 4.85
        offsets = zones.cells[zones.label == zone] - zones.centroids[zone]
        assert 1.2 <= np.hypot(offsets[:, 0], offsets[:, 1]).max() / 1000 < 1.75


def in_zone(zones, zone: int, px: float, py: float) -> bool:
    """Whether (px, py) falls in a raster cell labelled ``zone`` (rounding slack on edges)."""
    slack = 2e-3
    columns = {int((px + d) // RASTER_M) for d in (-slack, slack)}
    rows = {int((py + d) // RASTER_M) for d in (-slack, slack)}
    return any(
        0 <= i < COLUMNS and 0 <= j < ROWS and zones.label[j * COLUMNS + i] == zone
        for i in columns
        for j in rows
    )


def test_applications_lie_in_their_zone_away_from_the_gs_and_from_each_other(zones, documents):
    """Each app (GS centroid + (x, y)) is in its zone's cells, >= 50 m from the GS, 30 m apart."""
    for document in documents:
        zone, _, size = parse(document)
        apps = document["applications"]
        assert len(apps) == size
        assert [a["id"] for a in apps] == [f"A{k + 1}" for k in range(size)]
        cx, cy = zones.centroids[zone]
        for a in apps:
            assert in_zone(zones, zone, cx + a["x"], cy + a["y"]), (document["name"], a)
            assert math.hypot(a["x"], a["y"]) >= 50.0 - 1e-3, (document["name"], a)
        for a, b in itertools.combinations(apps, 2):
            gap = math.hypot(a["x"] - b["x"], a["y"] - b["y"])
            assert gap >= 30.0 - 2e-3, (document["name"], a, b)


def test_radios_and_demands_are_as_in_the_paper(documents):
    """3-radio relays, an unlimited GS, the paper's profile and integer demands in 100-1000."""
    for document in documents:
        assert document["relays"] == {"radios": 3}
        assert document["ground_station"] == {"radios": "unlimited"}
        assert document["radio_profile"] == "wap60g-paper"
        for a in document["applications"]:
            assert isinstance(a["demand_mbps"], int) and 100 <= a["demand_mbps"] <= 1000


def test_the_description_names_the_zone_and_its_area(zones, documents):
    """The description records the seed, the zone, its area and the topology."""
    for index in (0, 419):
        zone, topology, size = parse(documents[index])
        text = documents[index]["description"]
        assert text.startswith("skyhaul generate paradise --seed 1:")
        assert f"synthetic zone {zone + 1} of 14 ({zones.area_km2(zone):.2f} km^2" in text
        assert f"topology {topology + 1}, {size} applications" in text


def test_every_document_is_a_valid_instance(documents):
    """All 420 documents pass instance_from_document; the instance keeps the apps and radios."""
    for document in documents:
        instance = instance_from_document(document, source=document["name"])
        assert instance.name == document["name"]
        assert len(instance.applications) == len(document["applications"])
        assert instance.relay_radios.count == 3 and instance.ground_station.unlimited


# --- the GS radio rule and the finite-GS variants ---------------------------------------------

ROOT = Path(__file__).resolve().parents[2]
VARIANTS = {"paradise-enough": 0, "paradise-enough1": 1, "paradise-enough2": 2}


@pytest.fixture(scope="module")
def variants():
    """The 420 documents of each finite-GS suite, seed 1, by suite name (about 4.5 s)."""
    return {name: generate_suite(name, 1) for name in VARIANTS}


@pytest.mark.parametrize(
    ("text", "rule", "suite"),
    [
        ("unlimited", GsRadios("unlimited"), "paradise"),
        ("enough", GsRadios("enough"), "paradise-enough"),
        ("enough+1", GsRadios("enough", 1), "paradise-enough1"),
        ("enough+2", GsRadios("enough", 2), "paradise-enough2"),
        ("enough+63", GsRadios("enough", 63), "paradise-enough63"),
        ("1", GsRadios("fixed", 1), "paradise-gs1"),
        ("4", GsRadios("fixed", 4), "paradise-gs4"),
        ("64", GsRadios("fixed", 64), "paradise-gs64"),
    ],
)
def test_the_rule_parser_reads_every_form(text, rule, suite):
    """unlimited, enough, enough+K and N parse to their rule, text and suite name."""
    parsed = parse_gs_radios(text)
    assert parsed == rule
    assert parsed.text == text and parsed.suite == suite
    assert parse_gs_radios(parsed.text) == parsed


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("", "must be unlimited, enough, enough+K or N"),
        ("Enough", "must be unlimited, enough, enough+K or N"),
        (" enough", "must be unlimited, enough, enough+K or N"),
        ("enough+", "must be unlimited, enough, enough+K or N"),
        ("enough-1", "must be unlimited, enough, enough+K or N"),
        ("enough+1.5", "must be unlimited, enough, enough+K or N"),
        ("2.0", "must be unlimited, enough, enough+K or N"),
        ("-3", "must be unlimited, enough, enough+K or N"),
        ("\u0663", "must be unlimited, enough, enough+K or N"),  # an Arabic-Indic digit 3
        ("enough+0", "K in enough+K must lie in 1..63"),
        ("enough+64", "K in enough+K must lie in 1..63"),
        ("0", "N must lie in 1..64"),
        ("65", "N must lie in 1..64"),
        ("9" * 5000, "N must lie in 1..64"),
    ],
)
def test_the_rule_parser_refuses_bad_text_with_a_clear_message(text, problem):
    """Bad rules raise ValueError: one line saying what is allowed and quoting the text."""
    with pytest.raises(ValueError) as caught:
        parse_gs_radios(text)
    message = str(caught.value)
    assert message.startswith(problem) and "got " in message and "\n" not in message
    assert len(message) < 120  # a huge text is cut, not echoed


def test_the_registered_suites_are_the_documented_rules():
    """SUITES holds paradise and its three finite variants, each named after its rule."""
    assert SUITE_RULES == ("unlimited", "enough", "enough+1", "enough+2")
    assert {"paradise", *VARIANTS} <= set(SUITES)
    assert [parse_gs_radios(r).suite for r in SUITE_RULES] == ["paradise", *VARIANTS]
    assert [parse_gs_radios(r).arguments for r in SUITE_RULES] == ["paradise", *VARIANTS]
    assert parse_gs_radios("enough+3").arguments == "paradise --gs-radios enough+3"
    assert parse_gs_radios("4").arguments == "paradise --gs-radios 4"


def test_variants_differ_from_paradise_only_in_the_gs_name_and_description(documents, variants):
    """Instance for instance, every key but ground_station, name and description is equal."""
    for suite, docs in variants.items():
        assert len(docs) == len(documents) == 420
        for plain, variant in zip(documents, docs, strict=True):
            assert variant["name"] == plain["name"].replace("paradise", suite, 1)
            same = set(plain) - {"ground_station", "name", "description"}
            assert set(variant) == set(plain)
            assert list(variant) == list(plain)  # same key order in the file, too
            assert {k: variant[k] for k in same} == {k: plain[k] for k in same}


def test_m_is_ceil_of_total_demand_over_the_profile_cap_plus_k(variants):
    """ground_station.radios = ceil(sum of demands / wap60g-paper cap) + K, K = 0, 1, 2."""
    cap = load_bundled_profile("wap60g-paper").cap
    assert paradise_module.profile_cap_mbps() == cap
    for suite, extra in VARIANTS.items():
        for document in variants[suite]:
            total = sum(a["demand_mbps"] for a in document["applications"])
            assert document["ground_station"] == {"radios": math.ceil(total / cap) + extra}
            # the M - K radios of "enough" cover the demand, one fewer would not
            assert (document["ground_station"]["radios"] - extra) * cap >= total
            assert (document["ground_station"]["radios"] - extra - 1) * cap < total


def test_the_cap_is_read_from_the_profile_registry(zones, monkeypatch):
    """With a profile whose cap is 2000 Mbps, enough gives ceil(total / 2000) radios."""
    real = load_bundled_profile("wap60g-paper")
    looked_up = []

    def fake(name):
        looked_up.append(name)
        return dataclasses.replace(real, cap=2000.0)

    monkeypatch.setattr(paradise_module, "load_bundled_profile", fake)
    document = paradise_document(1, zones, 2, 3, 20, parse_gs_radios("enough"))
    total = sum(a["demand_mbps"] for a in document["applications"])
    assert looked_up == ["wap60g-paper"]
    assert document["ground_station"] == {"radios": math.ceil(total / 2000)}
    assert f"ceil({total} / 2000 Mbps) = {math.ceil(total / 2000)}" in document["description"]


def test_variant_names_are_unique_and_descriptions_give_the_rule_and_m(variants):
    """Names {suite}-zZZ-tTT-aAA, unique per suite; the description states the rule and M."""
    for suite, extra in VARIANTS.items():
        docs = variants[suite]
        assert len({d["name"] for d in docs}) == 420
        rule = "enough" if extra == 0 else f"enough+{extra}"
        plus = f" + {extra}" if extra else ""
        for document in docs:
            assert re.fullmatch(rf"{suite}-z\d\d-t\d\d-a\d\d", document["name"])
            total = sum(a["demand_mbps"] for a in document["applications"])
            m = document["ground_station"]["radios"]
            text = document["description"]
            assert text.startswith(f"skyhaul generate {suite} --seed 1:")
            assert f"GS radios {rule}: ceil({total} / 1000 Mbps){plus} = {m} evenly" in text


def test_variant_instances_have_m_evenly_spaced_gs_radios(variants):
    """Each variant builds an instance whose GS has M radios at 360/M degree spacing."""
    for docs in variants.values():
        for document in docs[::7]:
            m = document["ground_station"]["radios"]
            gs = instance_from_document(document, source=document["name"]).ground_station
            assert gs.count == m and not gs.unlimited
            assert np.allclose(gs.offsets, [2 * math.pi * k / m for k in range(m)])


def test_a_fixed_rule_gives_n_radios_to_every_instance(zones):
    """Rule N: {"radios": N} whatever the demand, and the same applications as paradise."""
    for size in SIZES:
        plain = paradise_document(1, zones, 5, 2, size)
        fixed = paradise_document(1, zones, 5, 2, size, parse_gs_radios("7"))
        assert fixed["ground_station"] == {"radios": 7}
        assert fixed["applications"] == plain["applications"]
        assert fixed["name"] == plain["name"].replace("paradise", "paradise-gs7")
        assert "skyhaul generate paradise --gs-radios 7 --seed 1:" in fixed["description"]
        assert "GS radios 7: 7 evenly spaced" in fixed["description"]


def test_a_rule_giving_more_radios_than_the_format_allows_is_an_input_error(zones):
    """enough+55 on a 20-application draw needs more than 64 radios: InputError naming gs_radios."""
    with pytest.raises(InputError) as caught:
        paradise_document(1, zones, 0, 0, 20, parse_gs_radios("enough+55"))
    assert caught.value.path == "gs_radios"
    assert "more than 64" in caught.value.problem


@pytest.mark.parametrize("suite", ["paradise", *VARIANTS])
def test_the_committed_folder_equals_a_regeneration(
    suite, documents, variants, tmp_path, monkeypatch
):
    """instances/SUITE holds exactly what the generator writes today, byte for byte."""
    monkeypatch.chdir(tmp_path)
    docs = documents if suite == "paradise" else variants[suite]
    write_suite(suite, docs, f"instances/{suite}", 1)
    committed, fresh = ROOT / "instances" / suite, tmp_path / "instances" / suite
    written = sorted(p.name for p in fresh.iterdir())
    assert written == sorted(p.name for p in committed.iterdir())
    assert len(written) == 421
    for name in written:
        assert (committed / name).read_bytes() == (fresh / name).read_bytes(), name


def test_the_unlimited_rule_keeps_the_paradise_documents(zones, documents):
    """paradise_document with the explicit unlimited rule is the paradise suite's instance."""
    unlimited = parse_gs_radios("unlimited")
    for index in (0, 150, 419):
        zone, topology, size = parse(documents[index])
        assert paradise_document(1, zones, zone, topology, size, unlimited) == documents[index]
    committed = ROOT / "instances" / "paradise" / "paradise-z01-t01-a05.json"
    assert dumps_json(documents[0]) == committed.read_text()
