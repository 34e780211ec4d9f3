"""Every command-line option of solve, verify, migrate and export-mission is range-checked.

The options are parsed before any file is read, so the positional files here need not exist:
a bad value must end the run at parse time with exit 2 and one line naming the option.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from skyhaul_opt.cli import main
from skyhaul_opt.configuration.files import read_solution
from skyhaul_opt.instance import read_instance
from skyhaul_opt.verifier import verify

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "instances" / "paper"

SOLVE = ["solve", "missing-instance.json"]
MIGRATE = ["migrate", "i.json", "a.json", "b.json", "-o", "p.json", "--depot"]
EXPORT = ["export-mission", "i.json", "p.json", "--out", "o"]
BAD_SOLVE_OPTIONS = [
    (["--target-lambda", "nan"], "--target-lambda"),
    (["--target-lambda", "1.5"], "--target-lambda"),
    (["--yaw-step", "nan"], "--yaw-step"),
    (["--yaw-step", "-1"], "--yaw-step"),
    (["--yaw-step", "0"], "--yaw-step"),
    (["--yaw-step", "-0"], "--yaw-step"),
    (["--yaw-step", "1e308"], "--yaw-step"),
    (["--budget", "-1"], "--budget"),
    (["--budget", "9" * 5000], "--budget"),
    (["--method", "steiner-mst", "--max-hop", "0"], "--max-hop"),
    (["--method", "steiner-mst", "--max-hop", "inf"], "--max-hop"),
    (["--method", "milp", "--relay-limit", "-1"], "--relay-limit"),
    (["--method", "milp", "--mip-gap", "nan"], "--mip-gap"),
    (["--method", "milp", "--mip-gap", "2"], "--mip-gap"),
    (["--method", "milp", "--time-limit", "0"], "--time-limit"),
    (["--method", "milp", "--time-limit", "1e999"], "--time-limit"),
    (["--method", "milp", "--threads", "0"], "--threads"),
    (["--method", "milp", "--ring-step", "0"], "--ring-step"),
    (["--method", "milp", "--ring-step", "-inf"], "--ring-step"),
    (["--method", "milp", "--ring-step", "1e-300"], "--ring-step"),
    (["--method", "milp", "--grid", "square", "--square-step", "1e-300"], "--square-step"),
    (["--method", "milp", "--angle-step", "1e-9"], "--angle-step"),
    (["--method", "milp", "--angle-step", "720"], "--angle-step"),
    (["--method", "milp", "--square-step", "nan"], "--square-step"),
    (["--method", "milp", "--segment-step", "-5"], "--segment-step"),
    (["--method", "milp", "--corridor", "-1"], "--corridor"),
    (["--method", "milp", "--yaws", "0"], "--yaws"),
    (["--method", "milp", "--yaws", "1.5"], "--yaws"),
]


def _one_line_naming(capsys, option: str) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert option in lines[0] and "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize(("extra", "option"), BAD_SOLVE_OPTIONS)
def test_bad_solve_options_exit_2_with_one_line(capsys, tmp_path, extra, option):
    """Non-finite, negative, out-of-range or non-integer values: exit 2 naming the option."""
    out = tmp_path / "never.json"
    with pytest.raises(SystemExit) as stop:
        main([*SOLVE, *extra, "-o", str(out)])
    assert stop.value.code == 2
    _one_line_naming(capsys, option)
    assert not out.exists()


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        (["verify", "i.json", "s.json", "--target-lambda", "nan"], "--target-lambda"),
        (["verify", "i.json", "s.json", "--target-lambda", "-0.5"], "--target-lambda"),
        ([*MIGRATE, "nan,0"], "--depot"),
        (
            [*MIGRATE, "1e308,0"],
            "--depot",
        ),
        ([*MIGRATE, "1,2,3"], "--depot"),
        ([*EXPORT, "--margin", "inf"], "--margin"),
        ([*EXPORT, "--margin", "1e308"], "--margin"),
        ([*EXPORT, "--fence-margin", "nan"], "--fence"),
        ([*EXPORT, "--fence-margin", "-1"], "--fence"),
        ([*EXPORT, "--fence-margin", "0"], "--fence"),
    ],
)
def test_bad_options_of_other_commands_exit_2_with_one_line(capsys, argv, option):
    """verify, migrate and export-mission check their numbers at parse time too."""
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2
    _one_line_naming(capsys, option)


def test_milp_budget_seeds_are_the_budget_heuristics_and_optimal_names_its_grid(tmp_path, capsys):
    """With --budget the MILP starts from two-step's budget answer, so it never reports less.

    Before, the automatic seeds were two-step's lambda = 1 configuration (too many relays for
    the budget, so unusable) and MinDrone: on exp1-far with one relay the MILP reported
    "optimal (proven)" at lambda 0.707 while two-step with the same budget reached 0.794.
    """
    instance = read_instance(PAPER / "exp1-far.json")
    heuristic, milp = tmp_path / "two-step.json", tmp_path / "milp.json"
    assert main(["solve", str(PAPER / "exp1-far.json"), "--budget", "1", "-o", str(heuristic)]) == 0
    coarse = ["--ring-step", "100", "--angle-step", "30", "--corridor", "100", "--yaws", "4"]
    argv = ["solve", str(PAPER / "exp1-far.json"), "--method", "milp", "--budget", "1", *coarse]
    assert main([*argv, "--threads", "1", "-o", str(milp)]) == 0
    text = capsys.readouterr().out
    assert "optimal (proven)" not in text
    assert "status    optimal on its grid (proven)" in text
    assert "grid      polar rings 100 m x 30 deg" in text and "4 yaws per period" in text
    lam = {}
    for name, path in (("two-step", heuristic), ("milp", milp)):
        report = verify(instance, read_solution(path).configuration, target=0.0)
        assert report.feasible and report.relay_count <= 1
        lam[name] = report.lam
    assert lam["milp"] >= lam["two-step"] - 1e-9
    assert json.loads(milp.read_text())["parameters"]["budget"] == 1
