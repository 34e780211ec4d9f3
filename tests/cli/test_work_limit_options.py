"""``skyhaul solve``'s time limit, progress lines and work-limit options reach the methods.

The limits themselves are tested on :func:`skyhaul_opt.solve.solve` in
``tests/test_workload.py``; here the command line must pass them on, say which option to raise
in its one line, keep progress on standard error and silence it with ``--quiet``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from skyhaul_opt.cli import main
from skyhaul_opt.configuration.files import read_solution
from skyhaul_opt.heuristics import clock as clock_module
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.instance.random_instances import random_document
from skyhaul_opt.verifier import verify

ROOT = Path(__file__).resolve().parents[2]
FAR = ROOT / "instances" / "paper" / "exp1-far.json"


def test_a_work_limit_option_refuses_with_one_line_and_raising_it_solves(tmp_path, capsys):
    """--max-estimated-relays 1 on exp1-far (chain bound 2): exit 2 naming the option; 100: 0."""
    out = tmp_path / "s.json"
    assert main(["solve", str(FAR), "--max-estimated-relays", "1", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--max-estimated-relays" in err[0] and "chain bound" in err[0]
    assert not out.exists()
    assert main(["solve", str(FAR), "--max-estimated-relays", "100", "--quiet"]) == 0


@pytest.mark.parametrize(
    ("method", "option"),
    [("milp", "--max-grid-points"), ("milp-steiner", "--max-grid-points")],
)
def test_the_milp_grid_limit_is_an_option(capsys, method, option):
    """The MILP's grid estimate is checked before the grid is built and names its option."""
    assert main(["solve", str(FAR), "--method", method, option, "10"]) == 2
    assert option in capsys.readouterr().err


@pytest.mark.parametrize("value", ["0", "-1", "nan", "1e999"])
def test_work_limit_values_are_range_checked(capsys, value):
    """Work limits are finite and > 0 (one line at parse time)."""
    with pytest.raises(SystemExit) as stop:
        main(["solve", str(FAR), "--max-table-mib", value])
    assert stop.value.code == 2
    assert "--max-table-mib" in capsys.readouterr().err


@pytest.mark.parametrize("method", ["steiner-mst", "min-drone"])
def test_one_pass_methods_refuse_a_time_limit(capsys, method):
    """steiner-mst and min-drone have no search to stop: --time-limit does not apply."""
    assert main(["solve", str(FAR), "--method", method, "--time-limit", "5"]) == 2
    assert "does not apply" in capsys.readouterr().err


def test_a_time_limit_on_40_applications_writes_a_verified_configuration(tmp_path, capsys):
    """two-step --time-limit 0.5 on 40 random applications: a verified file, marked stopped."""
    document = random_document(np.random.default_rng(7), "r40", 40, 2500.0)
    path = tmp_path / "r40.json"
    path.write_text(json.dumps(document))
    out = tmp_path / "s.json"
    assert main(["solve", str(path), "--time-limit", "0.5", "--quiet", "-o", str(out)]) == 0
    assert capsys.readouterr().err == ""
    solution = read_solution(out)
    assert solution.statistics["stopped"] == "time limit"
    instance = instance_from_document(document)
    assert verify(instance, solution.configuration, target=1.0).feasible


def test_progress_goes_to_stderr_and_quiet_silences_it(capsys, monkeypatch):
    """Progress lines of a long search go to standard error, never into the summary."""
    monkeypatch.setattr(clock_module, "PROGRESS_EVERY_S", 0.0)
    assert main(["solve", str(FAR), "--method", "air-part"]) == 0
    captured = capsys.readouterr()
    assert "radial: GS yaw" in captured.err and "radial: GS yaw" not in captured.out
    assert main(["solve", str(FAR), "--method", "air-part", "--quiet"]) == 0
    assert capsys.readouterr().err == ""
