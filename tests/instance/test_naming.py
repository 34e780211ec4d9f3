"""Generated relay ids: the prefix scheme that keeps them apart from the instance's own ids."""

from __future__ import annotations

import pytest

from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.instance.naming import relay_id, relay_namer, relay_prefix


@pytest.mark.parametrize(
    ("ids", "prefix"),
    [
        (["APP1", "A2"], "R"),
        (["R"], "R"),  # "R" alone is not prefix + digits
        (["R1"], "RR"),
        (["r7"], "RR"),  # case-insensitive
        (["R007"], "RR"),
        (["R1", "RR2"], "RRR"),
        (["R1", "rR2", "RRR3"], "RRRR"),
        (["RR1"], "R"),  # RR1 is "R" + "R1", not "R" + digits: R1, R2... cannot meet it
        (["R1x", "xR1", "R-1", "R_1"], "R"),
        (["GS", "gs", "GS1"], "R"),
    ],
)
def test_the_prefix_is_the_shortest_run_of_r_no_id_extends_by_digits(ids, prefix):
    """The prefix grows R, RR, ... only while some id is that prefix followed by digits."""
    assert relay_prefix(ids) == prefix


def test_generated_ids_never_equal_an_application_id():
    """With applications named like relays, ids 1..500 avoid every application id."""
    apps = ["R1", "R2", "r3", "RR1", "RR12", "R10"]
    document = {
        "name": "names",
        "radio_profile": "wap60g-paper",
        "ground_station": {"radios": "unlimited"},
        "relays": {"radios": 2},
        "applications": [
            {"id": name, "r": 100 + 40 * k, "theta_deg": 20 * k, "demand_mbps": 100}
            for k, name in enumerate(apps)
        ],
    }
    instance = instance_from_document(document)
    name = relay_namer(instance)
    generated = {name(k) for k in range(1, 501)}
    assert len(generated) == 500
    assert not {g.casefold() for g in generated} & {a.casefold() for a in apps}
    assert relay_id(instance, 1) == "RRR1"  # R and RR are both taken by R1 / RR1
