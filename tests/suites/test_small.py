"""The ``small`` suite: deterministic, 48 instances of the documented make-up, known feasible.

``small_documents`` takes about 16 s (the 3- and 4-application draws are filtered through
MaxCap), so the composition is checked with a stub and single instances are built with
``small_document``; the 1- and 2-application instances are cheap and checked in full.
"""

from __future__ import annotations

import itertools
import json
import math

import pytest

from skyhaul_opt import solve
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.suites import small
from skyhaul_opt.suites.small import (
    APP_COUNTS,
    DRAWS,
    RELAY_RADIOS,
    known_feasible,
    small_document,
    small_documents,
)
from skyhaul_opt.verifier.verify import verify

CHEAP = [
    (apps, radios, draw) for apps in (1, 2) for radios in RELAY_RADIOS for draw in range(DRAWS)
]
# 3- and 4-application instances whose first draw is feasible (fast to build)
LARGER = [(3, 2, 0), (3, 3, 0), (4, 3, 0), (4, 2, 5)]


def dump(document) -> str:
    return json.dumps(document, sort_keys=True)


@pytest.fixture(scope="module")
def cheap_documents():
    """The 24 one- and two-application instances of seed 1, by (apps, radios, draw)."""
    return {key: small_document(1, *key) for key in CHEAP}


def test_the_suite_is_48_instances_4_app_counts_x_2_radio_counts_x_6_draws(monkeypatch):
    """small_documents asks for every (apps, radios, draw) once, apps then radios then draw."""
    calls = []

    def stub(seed, apps, radios, draw):
        calls.append((seed, apps, radios, draw))
        return {"name": f"{apps}-{radios}-{draw}"}

    monkeypatch.setattr(small, "small_document", stub)
    documents = small_documents(7)
    assert len(documents) == 48 == len(APP_COUNTS) * len(RELAY_RADIOS) * DRAWS
    assert APP_COUNTS == (1, 2, 3, 4) and RELAY_RADIOS == (2, 3) and DRAWS == 6
    assert calls == [(7, *key) for key in itertools.product(APP_COUNTS, RELAY_RADIOS, range(6))]


def test_same_seed_gives_identical_documents(cheap_documents):
    """Building an instance again with the same arguments gives the same JSON, byte for byte."""
    for key in CHEAP[::5]:
        assert dump(small_document(1, *key)) == dump(cheap_documents[key])
    assert dump(small_document(1, *LARGER[0])) == dump(small_document(1, *LARGER[0]))


def test_a_different_seed_gives_different_documents(cheap_documents):
    """Seed 2 moves the applications of every instance (same names, other draws)."""
    for key in CHEAP[::3]:
        other = small_document(2, *key)
        assert other["name"] == cheap_documents[key]["name"]
        assert other["applications"] != cheap_documents[key]["applications"]


def test_each_instance_has_its_own_stream(cheap_documents):
    """Draws, radio counts and application counts are independent streams (no repeats)."""
    positions = [
        tuple((a["x"], a["y"]) for a in document["applications"])
        for document in cheap_documents.values()
    ]
    assert len(set(positions)) == len(positions)


def check_composition(document, apps: int, radios: int, draw: int) -> None:
    assert document["name"] == f"small-a{apps}-r{radios}-{draw:02d}"
    assert document["radio_profile"] == "wap60g-paper"
    expected_gs = {"radios": radios} if apps <= 2 else {"radios": "unlimited"}
    assert document["ground_station"] == expected_gs
    assert document["relays"] == {"radios": radios}
    applications = document["applications"]
    assert [a["id"] for a in applications] == [f"A{k + 1}" for k in range(apps)]
    for a in applications:
        # positions are rounded to the millimetre
        assert 200.0 - 1e-3 <= math.hypot(a["x"], a["y"]) <= 900.0 + 1e-3, a
        assert isinstance(a["demand_mbps"], int) and 100 <= a["demand_mbps"] <= 1000, a
    for a, b in itertools.combinations(applications, 2):
        assert math.hypot(a["x"] - b["x"], a["y"] - b["y"]) >= 30.0 - 2e-3, (a, b)


def test_one_and_two_application_instances_have_the_documented_make_up(cheap_documents):
    """Apps at 200-900 m, >= 30 m apart, integer demands 100-1000, GS radios == relay radios."""
    for (apps, radios, draw), document in cheap_documents.items():
        check_composition(document, apps, radios, draw)


@pytest.mark.parametrize("key", LARGER, ids=lambda k: f"a{k[0]}-r{k[1]}-{k[2]}")
def test_larger_instances_have_the_documented_make_up_and_are_feasible(key):
    """A few 3- and 4-app instances (unlimited GS): MaxCap verifies with at most 6 relays."""
    document = small_document(1, *key)
    check_composition(document, *key)
    assert_maxcap_verifies(document)


def assert_maxcap_verifies(document) -> None:
    instance = instance_from_document(document)
    result = solve(instance, "maxcap", 1.0)
    assert result.feasible, result.message
    solution, report = result.solution, result.report
    assert report.feasible and report.lam >= 1.0 - 1e-9
    independent = verify(instance, solution.configuration, target=1.0)
    assert independent.feasible and independent.lam >= 1.0 - 1e-9
    assert solution.configuration.relay_count <= small.MAX_RELAYS


def test_every_cheap_instance_is_valid_and_known_feasible(cheap_documents):
    """Each 1-2 app instance passes instance_from_document and MaxCap verifies at lambda=1."""
    for document in cheap_documents.values():
        assert known_feasible(document)
        assert_maxcap_verifies(document)


def test_known_feasible_rejects_an_infeasible_session(cheap_documents):
    """A 1200 Mbps demand fails the pre-solve check, so the filter rejects the draw."""
    document = json.loads(json.dumps(cheap_documents[(1, 2, 0)]))
    document["applications"][0]["demand_mbps"] = 1200
    assert known_feasible(document) is False


def test_rejected_draws_are_replaced_by_the_next_draws_of_the_same_stream(monkeypatch):
    """When the filter rejects attempts, the instance is the next draw, deterministically."""
    seen = []

    def reject_first_two(document):
        seen.append(document["applications"])
        return len(seen) > 2

    monkeypatch.setattr(small, "known_feasible", reject_first_two)
    document = small_document(1, 2, 3, 4)
    assert len(seen) == 3 and document["applications"] == seen[2]
    assert "(draw 3)" in document["description"]
    assert seen[0] != seen[2] and seen[1] != seen[2]
    seen.clear()
    assert dump(small_document(1, 2, 3, 4)) == dump(document)


def test_no_feasible_draw_raises_after_max_attempts(monkeypatch):
    """If every attempt is rejected, small_document gives up with a RuntimeError naming it."""
    monkeypatch.setattr(small, "known_feasible", lambda document: False)
    monkeypatch.setattr(small, "MAX_ATTEMPTS", 3)
    with pytest.raises(RuntimeError, match=r"small-a1-r2-00: no feasible draw in 3 attempts"):
        small_document(1, 1, 2, 0)
