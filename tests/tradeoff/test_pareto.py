"""The relays-vs-lambda curve: monotone, verified, its top point the method's own solve."""

from __future__ import annotations

import csv
import functools
from pathlib import Path

import pytest

from skyhaul_opt import solve
from skyhaul_opt.errors import InputError
from skyhaul_opt.instance import read_instance
from skyhaul_opt.tradeoff.pareto import knee_index, pareto_curve
from skyhaul_opt.verifier import verify

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "instances" / "paper"


@functools.cache
def _curve(method: str, name: str):
    # computed once per module: lns's curve on exp1-far takes about 12 s and two tests read it
    return pareto_curve(read_instance(PAPER / f"{name}.json"), method)


@pytest.mark.parametrize(("method", "name"), [("lns", "exp1-far"), ("two-step", "exp2")])
def test_curve_is_monotone_verified_and_ends_at_the_methods_solve(method, name):
    """More relays never lower the best lambda, and the last point is the method's solve.

    Every point's configuration has at most its budget of relays and verifies at its lambda.
    """
    instance = read_instance(PAPER / f"{name}.json")
    curve = _curve(method, name)
    lams = [p.lam for p in curve.points]
    assert lams == sorted(lams)
    for point in curve.points:
        assert point.relays is not None and point.relays <= point.budget
        report = verify(instance, point.configuration, target=0.0)
        assert report.lam == pytest.approx(point.lam, abs=1e-9)
    own = solve(instance, method, 1.0)
    assert own.feasible, own.message
    assert curve.points[-1].budget == own.configuration.relay_count
    assert curve.points[-1].configuration == own.configuration
    assert curve.points[-1].lam == pytest.approx(own.lam)


def test_exp1_far_lns_curve_matches_the_paper_and_the_milp():
    """exp1-far with lns: 0.11 with no relay, ~0.79 with one, 1 with two; the knee at one.

    No relay is MinDrone's 0.11; the paper's one relay restores ~800 of 900 Mbps; two relays
    are the MILP's count at lambda 1.
    """
    curve = _curve("lns", "exp1-far")
    assert [p.budget for p in curve.points] == [0, 1, 2]
    assert curve.points[0].lam == pytest.approx(0.1119, abs=1e-3)
    assert curve.points[1].lam > 0.75
    assert curve.points[2].lam >= 1 - 1e-6
    assert curve.knee == 1


def test_knee_is_the_point_farthest_above_the_chord():
    """A sharp rise then a plateau has its knee at the bend; straight lines have none."""
    assert knee_index([0.1, 0.8, 0.85, 0.9, 1.0]) == 1
    assert knee_index([0.0, 0.5, 1.0]) is None
    assert knee_index([0.5, 1.0]) is None


def test_methods_without_a_curve_are_refused():
    """min-drone has no relay count to vary: a one-line input error."""
    with pytest.raises(InputError, match="<argument>: method: the relays-vs-lambda curve takes"):
        pareto_curve(read_instance(PAPER / "exp1-far.json"), "min-drone")


def test_command_writes_the_csv_and_the_plot(skyhaul, tmp_path):
    """skyhaul solve --pareto writes the CSV (knee marked) and a PNG beside it.

    two-step's curve on exp1-far (lns's, which the tests above check, takes twice as long).
    """
    out = tmp_path / "curve.csv"
    result = skyhaul("solve", PAPER / "exp1-far.json", "--method", "two-step", "--pareto", out)
    assert result.returncode == 0, result.stderr
    rows = list(csv.DictReader(out.open()))
    assert [r["budget"] for r in rows] == [str(k) for k in range(7)]
    assert [r["knee"] for r in rows] == ["False", "True"] + ["False"] * 5
    assert (tmp_path / "curve.png").read_bytes()[:4] == b"\x89PNG"
    assert "<- knee" in result.stdout


@pytest.mark.parametrize(
    ("extra", "words"),
    [
        (["--method", "min-drone"], "takes --method"),
        (["-o", "s.json"], "does not combine with --output"),
        (["--budget", "1"], "does not combine with --budget"),
        (["--target-lambda", "0.5"], "does not combine with --target-lambda"),
    ],
)
def test_command_refuses_what_does_not_combine(skyhaul, tmp_path, extra, words):
    """One line naming --pareto, exit 2, nothing written."""
    out = tmp_path / "curve.csv"
    result = skyhaul("solve", PAPER / "exp1-far.json", "--pareto", out, *extra)
    assert result.returncode == 2
    assert words in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert not out.exists()


@pytest.mark.parametrize("name", ["curve.png", "curve", "."])
def test_command_refuses_a_curve_file_not_named_csv(skyhaul, tmp_path, name):
    """The CSV and its plot must not be one file: a name without .csv is refused in one line."""
    result = skyhaul("solve", PAPER / "exp1-far.json", "--pareto", tmp_path / name)
    assert result.returncode == 2
    assert "--pareto" in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert "Traceback" not in result.stderr
