"""solve, migrate and export-mission check their outputs before any work, and accept ``-o -``.

The rules of each kind of target (device nodes, folders, FIFOs, symlinks, read-only folders)
are tested on the write helper itself in ``tests/test_safe_output.py``; here the commands must apply
them up front (the instance named here does not even exist: the output is refused first) and
keep standard output clean when it carries the file.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from skyhaul_opt.cli import main
from skyhaul_opt.configuration.files import solution_from_document
from skyhaul_opt.instance import read_instance
from skyhaul_opt.verifier import verify

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "instances" / "paper"


def _one_line(capsys, *fragments: str) -> None:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert all(f in lines[0] for f in fragments), err
    assert "Traceback" not in err


@pytest.mark.parametrize("kind", ["folder", "fifo"])
def test_solve_refuses_a_non_regular_output_before_reading_the_instance(tmp_path, capsys, kind):
    """-o naming a folder or a FIFO: exit 2 naming --output, before the instance is read."""
    target = tmp_path / "out"
    if kind == "folder":
        target.mkdir()
    else:
        os.mkfifo(target)
    code = main(["solve", str(tmp_path / "no-such-instance.json"), "-o", str(target)])
    assert code == 2
    _one_line(capsys, "--output", str(target))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_write_model_into_a_missing_folder_is_refused_before_work(tmp_path, capsys):
    """--write-model is checked up front too (with its .map.json companion)."""
    model = tmp_path / "missing" / "m.mps"
    argv = ["solve", str(tmp_path / "no-such.json"), "--method", "milp", "--write-model"]
    assert main([*argv, str(model)]) == 2
    _one_line(capsys, "--write-model", "does not exist")


def test_solve_to_standard_output_carries_only_the_solution(capsys):
    """-o -: stdout is the solution file (valid, verified), the summary goes to stderr."""
    assert main(["solve", str(PAPER / "exp1-near.json"), "-o", "-"]) == 0
    captured = capsys.readouterr()
    solution = solution_from_document(json.loads(captured.out), source="<stdout>")
    instance = read_instance(PAPER / "exp1-near.json")
    assert verify(instance, solution.configuration, target=1.0).feasible
    assert "relays    " in captured.err and "written to" not in captured.err


def test_solve_through_a_symlink_replaces_its_target(tmp_path, capsys):
    """A symlink given to -o stays a symlink; the file it points to gets the solution."""
    target = tmp_path / "real.json"
    target.write_text("old\n")
    link = tmp_path / "link.json"
    link.symlink_to(target.name)
    assert main(["solve", str(PAPER / "exp1-near.json"), "-o", str(link), "--quiet"]) == 0
    assert link.is_symlink() and json.loads(target.read_text())["method"] == "two-step"


def test_migrate_to_standard_output_carries_only_the_plan(tmp_path, capsys):
    """migrate -o -: stdout is the plan JSON, the summary goes to stderr."""
    solution = tmp_path / "s.json"
    assert main(["solve", str(PAPER / "exp1-far.json"), "-o", str(solution), "--quiet"]) == 0
    capsys.readouterr()
    argv = ["migrate", str(PAPER / "exp1-far.json"), str(solution), "--from-ground", "-o", "-"]
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["format"] == "skyhaul-migration"
    assert "makespan" in captured.err and "plan written" not in captured.err


def test_migrate_refuses_a_folder_output_before_reading_anything(tmp_path, capsys):
    """migrate -o FOLDER: exit 2 naming --output, before the configurations are read."""
    argv = ["migrate", "no-such.json", "a.json", "--from-ground", "-o", str(tmp_path)]
    assert main(argv) == 2
    _one_line(capsys, "--output", "is a directory")


def test_export_refuses_a_file_as_its_folder_before_reading_anything(tmp_path, capsys):
    """export-mission --out naming a regular file: exit 2 naming --out, nothing read."""
    existing = tmp_path / "file"
    existing.write_text("keep\n")
    argv = ["export-mission", "no-such.json", "no-such-plan.json", "--out", str(existing)]
    assert main(argv) == 2
    _one_line(capsys, "--out", "is not a folder")
    assert existing.read_text() == "keep\n"


def test_an_empty_output_path_is_refused_not_ignored(capsys):
    """-o "": exit 2 naming --output (it used to be taken as "no output" and exit 0)."""
    assert main(["solve", str(PAPER / "exp1-near.json"), "-o", "", "--quiet"]) == 2
    _one_line(capsys, "--output", "empty")
