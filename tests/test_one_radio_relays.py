"""One-radio relays (``relays.radios: 1``, which the schema accepts): who takes them, who refuses.

Before the method-level check every relay method crashed on them with a ``ValueError`` from
the zig-zag builder. Now the chain methods refuse them with one line before any work, and the
MILP, whose tables compute any radio layout, solves with them (docs/design-notes.md).
"""

from __future__ import annotations

import pytest

from skyhaul_opt import MilpParams, solve
from skyhaul_opt.errors import InputError
from skyhaul_opt.formulations.grid import GridParameters
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.verifier import verify

CHAIN_METHODS = ("two-step", "air-part", "maxcap", "steiner-mst")


def _instance(b_position=(0.0, 170.0)):
    """A one-radio GS: A on its boresight, B (by default) 90 deg off, out of direct reach."""
    return instance_from_document(
        {
            "name": "one-radio",
            "radio_profile": "wap60g-paper",
            "ground_station": {"radios": 1},
            "relays": {"radios": 1},
            "applications": [
                {"id": "A", "x": 200.0, "y": 0.0, "demand_mbps": 100},
                {"id": "B", "x": b_position[0], "y": b_position[1], "demand_mbps": 100},
            ],
        }
    )


@pytest.mark.parametrize("method", CHAIN_METHODS)
def test_chain_methods_refuse_one_radio_relays_with_one_line(method):
    """The refusal names the field and the methods that can take the instance, exit 2."""
    with pytest.raises(InputError) as caught:
        solve(_instance(), method, **({"budget": 2} if method == "air-part" else {}))
    assert str(caught.value) == (
        f"<document>: relays.radios: {method} needs relays with at least 2 radios;"
        " use method='milp' or method='min-drone'"
    )
    assert caught.value.exit_code == 2


def test_the_milp_serves_a_session_through_a_one_radio_relay():
    """The MILP finds a verified configuration whose relay time-shares its single radio."""
    instance = _instance()
    grid = GridParameters(ring_step_m=50, angle_step_deg=15, yaw_count=6, corridor_m=60)
    result = solve(instance, "milp", params=MilpParams(grid=grid), auto_seed=False)
    assert result.feasible, result.message
    solution, report = result.solution, result.report
    assert solution.configuration.relay_count == 1
    assert report.feasible and report.lam == pytest.approx(1.0)
    assert verify(instance, solution.configuration, target=1.0).feasible


def test_min_drone_takes_one_radio_relays_it_does_not_use():
    """min-drone places no relay, so the relay layout does not matter to it."""
    result = solve(_instance(b_position=(150.0, 25.0)), "min-drone")
    assert result.feasible, result.message
    assert result.configuration.relay_count == 0


@pytest.mark.parametrize("method", CHAIN_METHODS)
def test_chain_methods_refuse_relay_radios_too_close_together(method):
    """Relay radios 0.5 deg apart: refused at once (before, two-step ran for over 10 minutes).

    A chain turns by 180 deg minus the radios' separation at every relay, so each hop would
    advance 0.4 % of its length (found by the fuzz harness on exp3-before).
    """
    document = {
        "name": "close-radios",
        "radio_profile": "wap60g-paper",
        "ground_station": {"radios": 2, "offsets_deg": [0, 180]},
        "relays": {"radios": 2, "offsets_deg": [0, 0.5]},
        "applications": [{"id": "A", "x": 0.0, "y": 360.0, "demand_mbps": 450}],
    }
    with pytest.raises(InputError, match=r"relays.offsets_deg: .* at least 60 deg apart"):
        solve(instance_from_document(document), method)


def test_the_milp_command_on_one_radio_relays_seeds_without_crashing(tmp_path, capsys):
    """skyhaul solve --method milp, as the chain methods' refusal recommends: no traceback.

    The command line seeds the MILP with two-step, which refuses one-radio relays; before, the
    seeding called the heuristic directly and its ValueError escaped as a traceback.
    """
    import json

    from skyhaul_opt.cli import main

    document = {
        "name": "one-radio",
        "radio_profile": "wap60g-paper",
        "ground_station": {"radios": 1},
        "relays": {"radios": 1},
        "applications": [
            {"id": "A", "x": 200.0, "y": 0.0, "demand_mbps": 100},
            {"id": "B", "x": 0.0, "y": 170.0, "demand_mbps": 100},
        ],
    }
    path = tmp_path / "one-radio.json"
    path.write_text(json.dumps(document))
    grid = ["--ring-step", "50", "--angle-step", "15", "--yaws", "6", "--corridor", "60"]
    code = main(["solve", str(path), "--method", "milp", *grid, "--quiet"])
    assert code == 0, capsys.readouterr().err
