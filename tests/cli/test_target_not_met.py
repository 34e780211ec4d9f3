"""skyhaul solve when the target is out of reach: the best solution is written, exit 3."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from skyhaul_opt.bounds import gs_capacity_bound
from skyhaul_opt.configuration.files import read_solution
from skyhaul_opt.heuristics import clock
from skyhaul_opt.instance import read_instance

from .test_bench_commands import in_process

ROOT = Path(__file__).resolve().parents[2]
# air-part reaches lambda ~0.81 only (~2 s); the GS capacity bound is 1.013
UNREACHABLE = ROOT / "instances" / "paradise-enough" / "paradise-enough-z02-t08-a05.json"


@pytest.fixture(autouse=True)
def no_progress_lines(monkeypatch):
    # progress lines (stderr, every 2 s on long runs) would depend on the machine's speed
    monkeypatch.setattr(clock, "PROGRESS_EVERY_S", 1e9)


def test_an_unreachable_target_writes_the_best_solution_and_exits_3(tmp_path, capsys):
    """Exit 3 with one line naming the best lambda and the bound; OUT is a verified solution.

    The summary of the best configuration goes to stdout; the file records the method, the
    level the configuration was built for as its target (the requested 1 in its statistics),
    and ``skyhaul verify`` accepts it as written and at its own lambda.
    """
    out = tmp_path / "best.json"
    result = in_process(capsys, "solve", UNREACHABLE, "--method", "air-part", "-o", out)
    assert result.returncode == 3, result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr

    document = json.loads(out.read_text())
    solution = read_solution(out)
    lam = document["metrics"]["lambda"]
    bound = gs_capacity_bound(read_instance(UNREACHABLE))
    assert 0.0 < lam < 1.0 and lam <= bound.lam
    message = lines[0]
    assert "air-part" in message and "reach lambda 1" in message
    assert f"best verified: lambda {lam:.4f} with {document['metrics']['relays']} relays" in message
    assert f"lambda <= {bound.lam:.4g}" in message and "not proven unreachable" in message

    assert solution.method == "air-part"
    assert solution.instance == "paradise-enough-z02-t08-a05"
    assert solution.configuration.relay_count == document["metrics"]["relays"]
    statistics = document["statistics"]
    assert statistics["target_met"] is False and statistics["reached_target"] <= lam + 1e-6
    assert solution.target_lambda == statistics["reached_target"]
    assert statistics["requested_target_lambda"] == 1.0
    assert statistics["gs_capacity_bound"] == pytest.approx(bound.lam)
    built = f"{solution.target_lambda:.4g}"
    assert f"lambda    {lam:.4f} (target 1 not met; built for {built})" in result.stdout
    assert f"solution written to {out}" in result.stdout

    for options in ([], ["--target-lambda", repr(lam)]):
        verified = in_process(capsys, "verify", UNREACHABLE, out, *options)
        assert verified.returncode == 0, verified.stdout + verified.stderr
        assert "FEASIBLE" in verified.stdout and "INFEASIBLE" not in verified.stdout


def test_nothing_found_at_any_lambda_exits_3_and_writes_nothing(tmp_path, capsys):
    """A single GS radio and six applications all around it: no chain at any lambda.

    Wherever the radio points, some application lies 150 deg or more off it, so that its
    chain's first hop (at most 30 deg off its bearing) is 120 deg or more off the boresight:
    no capacity even over the safety distance. The bisection finds nothing down to its floor;
    solve exits 3 with one line and writes no file (nor a temporary one).
    """
    document = {
        "name": "one-gs-radio-all-round",
        "radio_profile": "wap60g-paper",
        "ground_station": {"radios": 1},
        "relays": {"radios": 3},
        "applications": [
            {"id": f"A{k + 1}", "r": 100.0, "theta_deg": 60.0 * k, "demand_mbps": 100.0}
            for k in range(6)
        ],
    }
    instance = tmp_path / "instance.json"
    instance.write_text(json.dumps(document))
    out = tmp_path / "best.json"
    result = in_process(
        capsys, "solve", instance, "--method", "air-part", "--yaw-step", "10", "-o", out
    )
    assert result.returncode == 3, result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    assert "no GS yaw gives chains that reach lambda 1" in lines[0]
    assert "best verified" not in lines[0]
    assert result.stdout == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["instance.json"]
