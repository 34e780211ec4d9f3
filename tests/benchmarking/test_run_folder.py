"""The results folder of a run: resume in place, stage a fresh run, move it in when complete."""

from __future__ import annotations

from pathlib import Path

import pytest

from skyhaul_opt.benchmarking.results_file import ResultsFile
from skyhaul_opt.benchmarking.run_folder import open_run_folder, run_files, staging_folder
from skyhaul_opt.errors import InputError


def fill(folder: Path, text: str) -> None:
    """Write every file of a sim run into ``folder``, each holding ``text`` and its name."""
    folder.mkdir(parents=True, exist_ok=True)
    for name in run_files("sim"):
        (folder / name).write_text(f"{text} {name}")


def contents(folder: Path) -> dict[str, str]:
    """The files of a folder and their text."""
    return {p.name: p.read_text() for p in folder.iterdir() if p.is_file()}


def test_a_plain_run_writes_into_the_results_folder(tmp_path):
    """No --fresh and no staging folder: the run resumes in OUT itself (created if missing)."""
    folder = open_run_folder(tmp_path / "out", "sim", fresh=False)
    assert folder.work == folder.out == tmp_path / "out" and not folder.staged
    assert folder.out.is_dir()


def test_a_fresh_run_stages_and_leaves_the_old_results_until_promoted(tmp_path):
    """--fresh writes into OUT/sim.fresh; OUT's files are replaced only by promote()."""
    out = tmp_path / "out"
    fill(out, "old")
    folder = open_run_folder(out, "sim", fresh=True)
    assert folder.staged and folder.work == staging_folder(out, "sim") == out / "sim.fresh"
    fill(folder.work, "new")
    assert set(contents(out).values()) == {f"old {n}" for n in run_files("sim")}
    folder.promote()
    assert contents(out) == {n: f"new {n}" for n in run_files("sim")}
    assert not folder.work.exists()


def test_an_unfinished_fresh_run_is_resumed_without_fresh_and_discarded_with_it(tmp_path):
    """A staging folder with a run record: resumed by a plain run, emptied by --fresh."""
    out = tmp_path / "out"
    fill(out, "old")
    staging = open_run_folder(out, "sim", fresh=True).work
    (staging / "sim_run.json").write_text("{}")
    (staging / "sim.csv").write_text("partial")
    again = open_run_folder(out, "sim", fresh=False)
    assert again.work == staging and contents(staging)["sim.csv"] == "partial"
    anew = open_run_folder(out, "sim", fresh=True)
    assert anew.work == staging and contents(staging) == {}
    assert contents(out)["sim.csv"] == "old sim.csv"


def test_a_move_interrupted_after_the_run_record_is_finished_at_the_next_start(tmp_path):
    """Staging files but no run record (it moved first): the next start moves the rest."""
    out = tmp_path / "out"
    fill(out, "old")
    staging = staging_folder(out, "sim")
    fill(staging, "new")
    (staging / "sim_run.json").replace(out / "sim_run.json")  # the crash came after this
    folder = open_run_folder(out, "sim", fresh=False)
    assert not folder.staged and not staging.exists()
    assert contents(out) == {n: f"new {n}" for n in run_files("sim")}


def test_a_staging_folder_with_foreign_files_is_a_one_line_error(tmp_path):
    """--fresh never deletes a file it did not write: a foreign file stops it, untouched."""
    out = tmp_path / "out"
    staging = staging_folder(out, "sim")
    staging.mkdir(parents=True)
    (staging / "sim_run.json").write_text("{}")
    (staging / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="files a benchmark does not write"):
        open_run_folder(out, "sim", fresh=True)
    assert (staging / "notes.txt").read_text() == "mine"


def test_out_naming_a_file_is_refused(tmp_path):
    """An out folder naming an existing file is an InputError naming the out parameter."""
    (tmp_path / "f").write_text("")
    with pytest.raises(InputError, match="<argument>: out: "):
        open_run_folder(tmp_path / "f", "gap", fresh=False)


def test_finalize_leaves_a_complete_ordered_file_untouched(tmp_path):
    """finalize() on a file already complete and in order keeps its bytes and mtime."""
    results = ResultsFile(tmp_path / "r.csv", ("value",))
    results.append("a", [{"value": 1}])
    results.append("b", [{"value": 2}])
    results.finalize(["a", "b"])
    stamp = results.path.stat().st_mtime_ns
    data = results.path.read_bytes()
    results.finalize(["a", "b"])
    assert results.path.read_bytes() == data and results.path.stat().st_mtime_ns == stamp
    results.finalize(["b", "a"])  # another order is a rewrite
    assert results.path.read_bytes() != data
