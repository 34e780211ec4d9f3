"""skyhaul generate and skyhaul bench end to end, through the real executable.

The key property: killing ``skyhaul bench`` mid-run (SIGKILL) and starting it again yields the
same final CSV, byte for byte, as an uninterrupted run.

Each executable run costs about a second of start-up, so the error cases beyond the basic ones
call :func:`skyhaul_opt.cli.main` (what the console script runs) in this process.
"""

from __future__ import annotations

import csv
import io
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from skyhaul_opt.suites import write_suite
from skyhaul_opt.suites.paradise import make_zones, paradise_document
from skyhaul_opt.suites.small import small_document

SIM_INSTANCES = 12
MIN_RELAY_METHODS = ("two-step", "air-part", "maxcap", "lns")
GAP_METHODS = {*MIN_RELAY_METHODS, "steiner-mst", "min-drone", "milp"}


@pytest.fixture(scope="module")
def zones():
    """The paradise zones of seed 1."""
    return make_zones(1)


def tiny_suite(folder: Path, zones, count: int) -> Path:
    """A suite of ``count`` 5-application paradise instances (0.05-0.2 s of sim each)."""
    documents = [paradise_document(1, zones, k % 14, k // 14, 5) for k in range(count)]
    write_suite("tiny", documents, folder, 1)
    return folder


def complete_tasks(path: Path) -> list[str]:
    """The tasks of a results CSV that have all their rows (what a resume keeps)."""
    try:
        text = path.read_text()
    except FileNotFoundError:
        return []
    text = text[: text.rfind("\n") + 1]
    groups: dict[str, list[dict[str, str]]] = {}
    for row in csv.DictReader(io.StringIO(text)):
        groups.setdefault(row["task"], []).append(row)
    return [k for k, rows in groups.items() if len(rows) == int(rows[0]["task_rows"])]


def in_process(capsys, *args) -> subprocess.CompletedProcess[str]:
    """Run ``skyhaul ARGS`` through :func:`skyhaul_opt.cli.main` in this process."""
    from skyhaul_opt.cli import main

    try:
        code = main([str(a) for a in args])
    except SystemExit as stop:
        code = stop.code
    captured = capsys.readouterr()
    return subprocess.CompletedProcess(args, code, captured.out, captured.err)


def assert_one_line_error(result: subprocess.CompletedProcess[str], *fragments: str) -> None:
    assert result.returncode == 2, (result.returncode, result.stderr)
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert "Traceback" not in result.stderr
    for fragment in fragments:
        assert fragment in result.stderr, (fragment, result.stderr)


@pytest.fixture(scope="module")
def sim_suite(tmp_path_factory, zones) -> Path:
    """A 12-instance suite for the sim benchmark."""
    return tiny_suite(tmp_path_factory.mktemp("sim-suite"), zones, SIM_INSTANCES)


@pytest.fixture(scope="module")
def uninterrupted(skyhaul, sim_suite, tmp_path_factory) -> Path:
    """The results folder of an uninterrupted `skyhaul bench sim` run of the suite."""
    out = tmp_path_factory.mktemp("A")
    result = skyhaul("bench", "sim", sim_suite, "--out", out, "--jobs", "1", "--no-progress")
    assert result.returncode == 0, result.stderr
    return out


def test_an_uninterrupted_sim_run_writes_csv_report_and_plot(uninterrupted, sim_suite):
    """Exit 0; four verified rows per instance in suite order; the report and the PNG."""
    manifest = json.loads((sim_suite / "suite.json").read_text())
    rows = list(csv.DictReader(io.StringIO((uninterrupted / "sim.csv").read_text())))
    assert [r["task"] for r in rows[::4]] == manifest["instances"]
    assert {r["status"] for r in rows} == {"ok"}
    report = (uninterrupted / "sim_report.md").read_text()
    assert f"{SIM_INSTANCES} instances ({SIM_INSTANCES} in the suite)" in report
    assert f"- command: `skyhaul bench sim {sim_suite} --jobs 1 --out {uninterrupted}`" in report
    assert (uninterrupted / "sim.png").read_bytes()[:4] == b"\x89PNG"


def test_killing_bench_mid_run_and_resuming_gives_the_same_csv(
    skyhaul, sim_suite, uninterrupted, tmp_path
):
    """SIGKILL after the first instance is recorded, rerun: sim.csv equals the uninterrupted."""
    out = tmp_path / "B"
    results = out / "sim.csv"
    command = ["bench", "sim", sim_suite, "--out", out, "--jobs", "1", "--no-progress"]
    with open(tmp_path / "stderr.txt", "w") as errors:
        process = subprocess.Popen(
            [sys.executable, "-m", "skyhaul_opt", *map(str, command)],
            stdout=subprocess.DEVNULL,
            stderr=errors,
        )
        deadline = time.monotonic() + 120  # a guard against a hang, not a timed assertion
        try:
            while process.poll() is None and time.monotonic() < deadline:
                if complete_tasks(results):
                    break
                time.sleep(0.002)
            process.send_signal(signal.SIGKILL)
        finally:
            process.kill()
            process.wait()
    assert process.returncode == -signal.SIGKILL, (
        "the run ended before it could be killed: use more or larger instances",
        (tmp_path / "stderr.txt").read_text(),
    )
    at_kill = complete_tasks(results)
    assert 1 <= len(at_kill) < SIM_INSTANCES, at_kill
    assert not (out / "sim_report.md").exists()

    resumed = skyhaul(*command)
    assert resumed.returncode == 0, resumed.stderr
    assert results.read_bytes() == (uninterrupted / "sim.csv").read_bytes()
    assert (out / "sim_report.md").is_file()
    assert (out / "sim.png").read_bytes()[:4] == b"\x89PNG"

    def timed(folder: Path) -> list[tuple[str, str]]:
        text = (folder / "sim_times.csv").read_text()
        return [(r["task"], r["method"]) for r in csv.DictReader(io.StringIO(text))]

    assert timed(out) == timed(uninterrupted)


def test_a_resume_drops_a_torn_line_and_a_short_task(sim_suite, uninterrupted, tmp_path, capsys):
    """A CSV cut inside a task's rows and mid-line (no newline) resumes to the same bytes."""
    lines = (uninterrupted / "sim.csv").read_text().splitlines(keepends=True)
    header, rows = lines[0], lines[1:]
    assert len(rows) == 4 * SIM_INSTANCES
    out = tmp_path / "B"
    out.mkdir()
    # task 3 and 1 complete (out of order), two rows of task 5, and half a row of task 5
    kept = rows[8:12] + rows[0:4] + rows[16:18] + [rows[18][: len(rows[18]) // 2]]
    (out / "sim.csv").write_text(header + "".join(kept))
    assert complete_tasks(out / "sim.csv") == [rows[8].split(",")[0], rows[0].split(",")[0]]
    result = in_process(capsys, "bench", "sim", sim_suite, "--out", out, "--no-progress")
    assert result.returncode == 0, result.stderr
    assert (out / "sim.csv").read_bytes() == (uninterrupted / "sim.csv").read_bytes()


def test_gap_end_to_end_on_two_one_application_instances(skyhaul, tmp_path):
    """gap: exit 0, 7 rows per instance, the MILP proves optimality on both, bounds hold."""
    suite = tmp_path / "suite"
    write_suite("tiny-gap", [small_document(1, 1, 2, 0), small_document(1, 1, 3, 0)], suite, 1)
    out = tmp_path / "out"
    result = skyhaul("bench", "gap", suite, "--out", out, "--time-limit", "20", "--no-progress")
    assert result.returncode == 0, result.stderr
    rows = list(csv.DictReader(io.StringIO((out / "gap.csv").read_text())))
    assert len(rows) == 14
    by_instance: dict[str, dict[str, dict[str, str]]] = {}
    for row in rows:
        by_instance.setdefault(row["instance"], {})[row["method"]] = row
    assert list(by_instance) == ["small-a1-r2-00", "small-a1-r3-00"]
    for instance, methods in by_instance.items():
        assert set(methods) == GAP_METHODS and len(methods) == 7, instance
        milp = methods["milp"]
        assert milp["status"] == "ok" and milp["milp_status"] == "optimal"
        relays = int(milp["relays"])
        assert relays == int(milp["milp_relays"])
        for method in MIN_RELAY_METHODS:
            assert methods[method]["status"] == "ok"
            assert relays <= int(methods[method]["relays"]), (instance, method)
            assert int(methods[method]["gap_relays"]) == int(methods[method]["relays"]) - relays
        assert relays >= int(milp["chain_bound"])
        assert relays >= int(milp["grid_steiner"])
    report = (out / "gap_report.md").read_text()
    assert "**the MILP proved optimality on 2 of 2 instances**" in report
    assert f"- command: `skyhaul bench gap {suite} --jobs 1 --time-limit 20 --out {out}`" in report
    assert "- parameters: MILP time limit 20.0 s, HiGHS threads 1" in report
    assert (out / "gap.png").read_bytes()[:4] == b"\x89PNG"
    assert (out / "gap_times.csv").is_file()


def test_a_suite_name_is_looked_up_under_instances_and_results_go_to_benchmarks(
    tmp_path, zones, monkeypatch, capsys
):
    """`skyhaul bench sim NAME` (in a folder) reads instances/NAME, writes benchmarks/results."""
    tiny_suite(tmp_path / "instances" / "tiny", zones, 1)
    monkeypatch.chdir(tmp_path)
    result = in_process(capsys, "bench", "sim", "tiny", "--no-progress")
    assert result.returncode == 0, result.stderr
    results = tmp_path / "benchmarks" / "results" / "tiny"
    assert complete_tasks(results / "sim.csv") == ["paradise-z01-t01-a05.json"]
    assert (results / "sim_report.md").is_file()


def test_bench_argument_errors_are_one_line_with_exit_2(skyhaul, tmp_path, sim_suite):
    """The executable: a missing suite folder and --jobs 0 are one-line exit-2 errors."""
    assert_one_line_error(
        skyhaul("bench", "sim", "/nonexistent", "--out", tmp_path / "o"), "no suite folder"
    )
    assert_one_line_error(
        skyhaul("bench", "sim", sim_suite, "--jobs", "0", "--out", tmp_path / "o"), "--jobs"
    )
    assert not (tmp_path / "o").exists()


def test_more_bench_errors_are_one_line_with_exit_2(tmp_path, sim_suite, capsys):
    """No manifest, --time-limit 0 or nan, an unknown benchmark: one line, exit 2."""
    out = tmp_path / "o"
    assert_one_line_error(in_process(capsys, "bench", "sim", tmp_path, "--out", out), "suite.json")
    for limit in ("0", "-1", "nan"):
        result = in_process(capsys, "bench", "gap", sim_suite, "--time-limit", limit, "--out", out)
        assert_one_line_error(result, "--time-limit")
    assert_one_line_error(in_process(capsys, "bench", "nope", sim_suite), "invalid choice")
    assert not out.exists()


def test_bench_refuses_a_results_file_of_other_columns(tmp_path, sim_suite, capsys):
    """An existing sim.csv with another header is a one-line error and is left untouched."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "sim.csv").write_text("task,task_rows,something,else\n")
    assert_one_line_error(
        in_process(capsys, "bench", "sim", sim_suite, "--out", out, "--no-progress"),
        "other columns",
    )
    assert (out / "sim.csv").read_text() == "task,task_rows,something,else\n"


@pytest.fixture
def corrupt_suite(tmp_path, zones) -> Path:
    """A 2-instance suite whose second instance file has a negative demand."""
    folder = tiny_suite(tmp_path / "suite", zones, 2)
    path = folder / "paradise-z02-t01-a05.json"
    document = json.loads(path.read_text())
    document["applications"][0]["demand_mbps"] = -5
    path.write_text(json.dumps(document))
    return folder


def test_a_bad_instance_file_stops_the_run_with_one_line_and_keeps_the_done_tasks(
    corrupt_suite, tmp_path, capsys
):
    """--jobs 1: the bad file is a one-line exit-2 error; the instance before it is kept.

    --quiet, because the start notice is progress output like the bar, not part of the error.
    """
    out = tmp_path / "out"
    result = in_process(capsys, "bench", "sim", corrupt_suite, "--out", out, "--quiet")
    assert_one_line_error(result, "paradise-z02-t01-a05.json", "demand_mbps")
    assert complete_tasks(out / "sim.csv") == ["paradise-z01-t01-a05.json"]


def test_a_bad_instance_file_with_two_jobs_is_also_one_line(skyhaul, corrupt_suite, tmp_path):
    """--jobs 2: the same one-line exit-2 error as with one job."""
    out = tmp_path / "out"
    result = skyhaul("bench", "sim", corrupt_suite, "--out", out, "--jobs", "2", "--quiet")
    assert_one_line_error(result, "paradise-z02-t01-a05.json", "demand_mbps")


def test_bench_out_naming_an_existing_file_is_one_line(skyhaul, tmp_path, sim_suite):
    """--out FILE is a one-line exit-2 error naming the file."""
    target = tmp_path / "taken"
    target.write_text("")
    assert_one_line_error(skyhaul("bench", "sim", sim_suite, "--out", target), "taken")


def test_generate_an_unknown_suite_is_an_argparse_error(skyhaul, tmp_path):
    """`skyhaul generate nope` exits 2 with one line and writes nothing."""
    result = skyhaul("generate", "nope", "--out", "x", cwd=tmp_path)
    assert_one_line_error(result, "invalid choice", "nope")
    assert list(tmp_path.iterdir()) == []


def test_generate_paradise_writes_420_instances_and_a_manifest(skyhaul, tmp_path, zones):
    """421 files: 420 instances, in manifest order, equal to the generator's, and suite.json."""
    out = tmp_path / "paradise"
    result = skyhaul("generate", "paradise", "--out", out)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("420 instances of paradise (seed 1) written")
    files = sorted(p.name for p in out.iterdir())
    assert len(files) == 421 and "suite.json" in files
    manifest = json.loads((out / "suite.json").read_text())
    assert manifest["suite"] == "paradise" and manifest["seed"] == 1
    assert manifest["command"] == f"skyhaul generate paradise --out {out.as_posix()} --seed 1"
    assert sorted([*manifest["instances"], "suite.json"]) == files
    assert manifest["instances"][0] == "paradise-z01-t01-a05.json"
    assert manifest["instances"][-1] == "paradise-z14-t10-a20.json"
    for zone, topology, size in ((0, 0, 5), (13, 9, 20)):
        expected = paradise_document(1, zones, zone, topology, size)
        written = json.loads((out / f"{expected['name']}.json").read_text())
        assert written == expected


@pytest.fixture(scope="module")
def pair_suite(tmp_path_factory, zones) -> Path:
    """A 2-instance suite (a fraction of a second of sim)."""
    return tiny_suite(tmp_path_factory.mktemp("pair-suite"), zones, 2)


def snapshot(folder: Path) -> dict[str, tuple[bytes, int]]:
    """Every file of a folder (recursively): its bytes and modification time (ns)."""
    return {
        str(p.relative_to(folder)): (p.read_bytes(), p.stat().st_mtime_ns)
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def test_a_rerun_that_computes_nothing_leaves_every_file_untouched(pair_suite, tmp_path, capsys):
    """Run twice: the second says 'nothing to compute' and changes no byte and no mtime."""
    out = tmp_path / "out"
    first = in_process(capsys, "bench", "sim", pair_suite, "--out", out)
    assert first.returncode == 0, first.stderr
    assert f"starting: no results yet in {out / 'sim.csv'}; 2 tasks to run" in first.stderr
    before = snapshot(out)
    assert set(before) == {"sim.csv", "sim_times.csv", "sim_run.json", "sim_report.md", "sim.png"}
    second = in_process(capsys, "bench", "sim", pair_suite, "--out", out)
    assert second.returncode == 0, second.stderr
    assert second.stdout == (
        f"nothing to compute: 2 of 2 tasks already in {out / 'sim.csv'}; reports left"
        " unchanged; --fresh to re-run\n"
    )
    assert second.stderr == ""  # no notice and no progress bar
    assert snapshot(out) == before


def test_a_complete_csv_without_reports_gets_its_reports(pair_suite, tmp_path, capsys):
    """Nothing to compute but a report missing (a run killed before it): the reports are written."""
    out = tmp_path / "out"
    assert in_process(capsys, "bench", "sim", pair_suite, "--out", out, "--quiet").returncode == 0
    (out / "sim_report.md").unlink()
    csv_before = (out / "sim.csv").read_bytes()
    result = in_process(capsys, "bench", "sim", pair_suite, "--out", out, "--quiet")
    assert result.returncode == 0 and "nothing to compute" not in result.stdout
    assert (out / "sim_report.md").is_file() and (out / "sim.csv").read_bytes() == csv_before


def test_a_resume_says_from_where_and_how_to_start_afresh(pair_suite, tmp_path, capsys):
    """One task of two in the CSV: stderr names the file, the count and --fresh / --out."""
    out = tmp_path / "out"
    assert in_process(capsys, "bench", "sim", pair_suite, "--out", out, "--quiet").returncode == 0
    lines = (out / "sim.csv").read_text().splitlines(keepends=True)
    (out / "sim.csv").write_text("".join(lines[:5]))  # header and the first task's four rows
    result = in_process(capsys, "bench", "sim", pair_suite, "--out", out, "--no-progress")
    assert result.returncode == 0, result.stderr
    assert result.stderr == (
        f"resuming from {out / 'sim.csv'}: 1 of 2 tasks already there, 1 to run (--fresh"
        " re-runs them all, --out DIR writes to another folder)\n"
    )


def test_quiet_prints_nothing_on_stderr(pair_suite, tmp_path, capsys):
    """--quiet: no notice and no progress bar; the closing line on stdout stays."""
    result = in_process(capsys, "bench", "sim", pair_suite, "--out", tmp_path / "o", "--quiet")
    assert result.returncode == 0 and result.stderr == ""
    assert result.stdout.startswith("2 instances; results in ")


def interrupt_second_task(monkeypatch) -> None:
    """Make the sim task raise KeyboardInterrupt (a Ctrl-C) on its second instance."""
    from skyhaul_opt.benchmarking import sim

    calls = []

    def work(path):
        calls.append(path)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return sim.sim_task(path)

    monkeypatch.setattr(sim, "sim_work", lambda: work)


def test_an_interrupted_fresh_run_leaves_the_old_results_and_is_resumed(
    pair_suite, tmp_path, capsys, monkeypatch
):
    """--fresh stopped half-way: OUT unchanged; the plain command resumes it, then it replaces."""
    out = tmp_path / "out"
    assert in_process(capsys, "bench", "sim", pair_suite, "--out", out, "--quiet").returncode == 0
    old = snapshot(out)
    with monkeypatch.context() as patch:
        interrupt_second_task(patch)
        stopped = in_process(capsys, "bench", "sim", pair_suite, "--out", out, "--fresh")
    assert stopped.returncode == 130
    assert stopped.stderr.startswith(
        f"fresh run: all 2 tasks, written to {out / 'sim.fresh'}/; the results and reports in"
        f" {out / 'sim.csv'} (2 of 2 tasks) are replaced only when it completes\n"
    )
    assert {k: v for k, v in snapshot(out).items() if not k.startswith("sim.fresh")} == old
    assert complete_tasks(out / "sim.fresh" / "sim.csv") == ["paradise-z01-t01-a05.json"]

    resumed = in_process(capsys, "bench", "sim", pair_suite, "--out", out, "--no-progress")
    assert resumed.returncode == 0, resumed.stderr
    assert resumed.stderr.startswith(
        f"resuming the unfinished --fresh run in {out / 'sim.fresh'}/: 1 of 2 tasks done"
    )
    assert not (out / "sim.fresh").exists()
    assert (out / "sim.csv").read_bytes() == old["sim.csv"][0]  # deterministic results
    assert (out / "sim_report.md").stat().st_mtime_ns != old["sim_report.md"][1]


def test_results_of_other_parameters_need_fresh(pair_suite, tmp_path, capsys):
    """A plain run refuses results made otherwise (one line naming --fresh); --fresh replaces."""
    out = tmp_path / "out"
    assert in_process(capsys, "bench", "sim", pair_suite, "--out", out, "--quiet").returncode == 0
    record = out / "sim_run.json"
    record.write_text(record.read_text().replace("methods ", "methods old, "))
    changed = record.read_bytes()
    assert_one_line_error(in_process(capsys, "bench", "sim", pair_suite, "--out", out), "--fresh")
    assert record.read_bytes() == changed
    result = in_process(capsys, "bench", "sim", pair_suite, "--out", out, "--fresh", "--quiet")
    assert result.returncode == 0, result.stderr
    assert "methods old" not in record.read_text() and not (out / "sim.fresh").exists()
    assert "--fresh`" in (out / "sim_report.md").read_text()  # the recorded command


BAD_OPTIONS = [
    ("bench", "--jobs", "0"),
    ("bench", "--jobs", "-1"),
    ("bench", "--jobs", "257"),
    ("bench", "--jobs", "1.5"),
    ("bench", "--jobs", "two"),
    ("bench", "--jobs", "9" * 40),
    ("bench", "--time-limit", "0"),
    ("bench", "--time-limit", "-5"),
    ("bench", "--time-limit", "nan"),
    ("bench", "--time-limit", "inf"),
    ("bench", "--time-limit", "1e9"),
    ("bench", "--time-limit", "soon"),
    ("bench", "--out", ""),
    ("generate", "--seed", "-1"),
    ("generate", "--seed", str(2**32)),
    ("generate", "--seed", "1.5"),
    ("generate", "--seed", "nan"),
    ("generate", "--seed", "9" * 5000),
    ("generate", "--out", ""),
]


@pytest.mark.parametrize(("command", "option", "value"), BAD_OPTIONS)
def test_every_bad_option_value_is_one_line_exit_2_before_any_work(
    command, option, value, pair_suite, tmp_path, monkeypatch, capsys
):
    """A bad value: exit 2, one stderr line naming the option, no traceback, nothing written."""
    monkeypatch.chdir(tmp_path)
    if command == "bench":
        args = ["bench", "sim", pair_suite, "--out", "results", option, value]
    else:
        args = ["generate", "small", "--out", "suite", option, value]
    result = in_process(capsys, *args)
    assert_one_line_error(result, f"argument {option}: ")
    assert result.stdout == ""
    assert list(tmp_path.iterdir()) == []
