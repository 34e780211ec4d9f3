"""``skyhaul bench sim|gap SUITE --report-only``: re-render the reports, run nothing.

The key properties: the results files keep their bytes (even a torn CSV is not repaired), the
report is rewritten with the original run's command and provenance plus one line saying it was
re-rendered, and re-rendering twice does not stack those lines.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from skyhaul_opt.suites import write_suite
from skyhaul_opt.suites.paradise import make_zones, paradise_document
from skyhaul_opt.suites.small import small_document

from .test_bench_commands import assert_one_line_error, in_process, snapshot, tiny_suite

RESULTS = ("sim.csv", "sim_times.csv", "sim_run.json")


@pytest.fixture(scope="module")
def suite(tmp_path_factory) -> Path:
    """Two 5-application paradise instances (a fraction of a second of sim)."""
    return tiny_suite(tmp_path_factory.mktemp("suite"), make_zones(1), 2)


@pytest.fixture
def ran(suite, tmp_path, capsys) -> Path:
    """A results folder after one complete `skyhaul bench sim` run of the suite."""
    out = tmp_path / "out"
    result = in_process(capsys, "bench", "sim", suite, "--out", out, "--quiet")
    assert result.returncode == 0, result.stderr
    return out


def results(out: Path) -> dict[str, tuple[bytes, int]]:
    """The results files of a folder: bytes and modification time."""
    return {k: v for k, v in snapshot(out).items() if k in RESULTS}


def test_report_only_rewrites_the_report_and_leaves_the_results(suite, ran, capsys):
    """CSVs and run record unchanged; report and plot rewritten; the run's own words kept."""
    before = results(ran)
    original = (ran / "sim_report.md").read_text()
    (ran / "sim_report.md").write_text("stale\n")
    (ran / "sim.png").unlink()
    result = in_process(capsys, "bench", "sim", suite, "--out", ran, "--report-only")
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith(f"report re-rendered from {ran / 'sim.csv'} (2 of 2 tasks)")
    assert results(ran) == before
    assert (ran / "sim.png").read_bytes()[:4] == b"\x89PNG"
    report = (ran / "sim_report.md").read_text().splitlines()
    rendered = [line for line in report if line.startswith("- report re-rendered")]
    assert rendered == [
        next(line for line in report if line.startswith("- report re-rendered from the results"))
    ]
    assert f"`skyhaul bench sim {suite} --out {ran} --report-only`" in rendered[0]
    # the same report as the run wrote, the command and provenance included, plus that line
    assert [line for line in report if line not in rendered] == original.splitlines()
    assert f"- command: `skyhaul bench sim {suite} --jobs 1 --out {ran}`" in report


def test_report_only_twice_keeps_the_run_s_provenance_and_one_note(suite, ran, capsys):
    """A re-render of a re-rendered report: still the run's command, one re-render line."""
    original = (ran / "sim_report.md").read_text().splitlines()
    for _ in range(2):
        result = in_process(capsys, "bench", "sim", suite, "--out", ran, "--report-only")
        assert result.returncode == 0, result.stderr
    report = (ran / "sim_report.md").read_text().splitlines()
    assert sum(line.startswith("- report re-rendered") for line in report) == 1
    assert report[:4] == original[:4]  # title, blank, command, provenance
    gs = "- GS reading: unlimited: every session its own aligned GS radio (2 instances)"
    assert gs in report and gs in original


def test_report_only_does_not_repair_a_torn_csv(suite, ran, capsys):
    """A torn last line stays as it is; the report covers the complete tasks."""
    torn = (ran / "sim.csv").read_bytes() + b"paradise-z09-t01-a05.json,4,parad"
    (ran / "sim.csv").write_bytes(torn)
    result = in_process(capsys, "bench", "sim", suite, "--out", ran, "--report-only")
    assert result.returncode == 0, result.stderr
    assert (ran / "sim.csv").read_bytes() == torn
    assert "- suite: 2 instances (2 in the suite)" in (ran / "sim_report.md").read_text()


def test_report_only_without_results_is_one_line_and_writes_nothing(suite, tmp_path, capsys):
    """No sim.csv in OUT (or one without a complete task): exit 2, one line, nothing written."""
    out = tmp_path / "empty"
    result = in_process(capsys, "bench", "sim", suite, "--out", out, "--report-only")
    assert_one_line_error(result, str(out / "sim.csv"), "no results", "--report-only")
    assert not out.exists()
    out.mkdir()
    header = "task,task_rows,instance,apps,method,status,relays,lambda,satisfaction,bound\n"
    (out / "sim.csv").write_text(header)
    result = in_process(capsys, "bench", "sim", suite, "--out", out, "--report-only")
    assert_one_line_error(result, "no complete task")
    assert sorted(p.name for p in out.iterdir()) == ["sim.csv"]


def test_report_only_refuses_another_suite_s_results_and_fresh(ran, tmp_path, capsys):
    """Results of other instances, or --fresh with --report-only: one line, exit 2."""
    other = tmp_path / "other"
    write_suite("tiny", [paradise_document(1, make_zones(1), 5, 0, 5)], other, 1)
    before = snapshot(ran)
    result = in_process(capsys, "bench", "sim", other, "--out", ran, "--report-only")
    assert_one_line_error(result, "sim_run.json", "another suite or set of instances")
    result = in_process(capsys, "bench", "sim", other, "--out", ran, "--report-only", "--fresh")
    assert_one_line_error(result, "--report-only", "--fresh")
    assert snapshot(ran) == before


def test_report_only_reads_results_made_before_the_bound_column(suite, ran, capsys):
    """An old sim.csv without `bound` renders, its bounds unknown; the file is not changed."""
    lines = (ran / "sim.csv").read_text().splitlines(keepends=True)
    old = "".join(line[: line.rstrip("\n").rfind(",")] + "\n" for line in lines)
    assert old.startswith("task,task_rows,instance,apps,method,status,relays,lambda,satisfaction\n")
    (ran / "sim.csv").write_text(old)
    result = in_process(capsys, "bench", "sim", suite, "--out", ran, "--report-only")
    assert result.returncode == 0, result.stderr
    assert (ran / "sim.csv").read_text() == old
    assert "- GS capacity bound: not recorded" in (ran / "sim_report.md").read_text()


def test_gap_report_only_keeps_the_run_s_provenance(tmp_path, capsys):
    """gap: the CSVs unchanged; the re-render note joins the provenance line, once."""
    suite = tmp_path / "suite"
    write_suite("tiny-gap", [small_document(1, 1, 2, 0)], suite, 1)
    out = tmp_path / "out"
    args = ("bench", "gap", suite, "--out", out, "--time-limit", "20")
    assert in_process(capsys, *args, "--quiet").returncode == 0
    before = {k: v for k, v in snapshot(out).items() if k.endswith((".csv", ".json"))}
    original = (out / "gap_report.md").read_text().splitlines()
    for _ in range(2):
        assert in_process(capsys, *args, "--report-only").returncode == 0
    assert {k: v for k, v in snapshot(out).items() if k.endswith((".csv", ".json"))} == before
    report = (out / "gap_report.md").read_text().splitlines()
    provenance = original[3].removesuffix("; 1 job(s)")
    assert report[3].startswith(f"{provenance} [report re-rendered from the results")
    assert report[3].endswith("; the results were not changed]; 1 job(s)")
    assert report[3].count("re-rendered") == 1
    assert report[:3] + report[4:] == original[:3] + original[4:]


def test_the_run_record_keeps_the_report_s_command_and_provenance(suite, ran, capsys):
    """sim_run.json holds the command, provenance and jobs of the report; a rerun accepts it."""
    record = json.loads((ran / "sim_run.json").read_text())
    report = (ran / "sim_report.md").read_text().splitlines()
    assert f"- command: `{record['command']}`" in report
    assert f"- {record['provenance']}; {record['jobs']} job(s)" in report
    again = in_process(capsys, "bench", "sim", suite, "--out", ran)
    assert again.returncode == 0 and again.stdout.startswith("nothing to compute")


def test_an_old_run_record_falls_back_to_the_report_header(suite, ran, capsys):
    """An old record without them: the report's header is used; with no report, 'not recorded'."""
    record = json.loads((ran / "sim_run.json").read_text())
    old = {k: record[k] for k in ("suite", "seed", "instances_sha256", "parameters")}
    (ran / "sim_run.json").write_text(json.dumps(old, indent=2) + "\n")
    command = f"- command: `{record['command']}`"
    assert in_process(capsys, "bench", "sim", suite, "--out", ran, "--report-only").returncode == 0
    assert command in (ran / "sim_report.md").read_text().splitlines()
    (ran / "sim_report.md").unlink()
    assert in_process(capsys, "bench", "sim", suite, "--out", ran, "--report-only").returncode == 0
    report = (ran / "sim_report.md").read_text()
    assert "- command: `not recorded in the folder`" in report
    assert "- provenance not recorded; ? job(s)" in report
