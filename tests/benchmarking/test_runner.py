"""run_tasks: the same results with one or two processes, and a rerun resumes, not repeats."""

from __future__ import annotations

import time
from functools import partial
from pathlib import Path

import pytest

from skyhaul_opt.benchmarking import sim
from skyhaul_opt.benchmarking.results_file import ResultsFile
from skyhaul_opt.benchmarking.runner import TaskResult, run_tasks
from skyhaul_opt.suites import read_suite, write_suite
from skyhaul_opt.suites.paradise import make_zones, paradise_document

called: list[str] = []


def counting_work(path: Path) -> TaskResult:
    """sim_task, recording each call (jobs=1 runs in this process)."""
    called.append(path.name)
    return sim.sim_task(path)


def must_not_run(path: Path) -> TaskResult:
    """A task function for runs that have nothing left to do."""
    raise AssertionError(f"{path.name} was run again")


def failing_work(path: Path, marks: Path) -> TaskResult:
    """Fail on ``bad*``; other tasks take a moment and leave a mark when they finish."""
    if path.name.startswith("bad"):
        raise ValueError("boom")
    time.sleep(0.2)  # so that the failure is seen while these are still queued or running
    (marks / path.name).write_text("done")
    return TaskResult([{"name": path.name, "value": 1}], [{"method": "x", "seconds": 0.0}])


@pytest.fixture(scope="module")
def suite(tmp_path_factory) -> list[Path]:
    """A 4-instance suite of 5-application paradise instances."""
    zones = make_zones(1)
    documents = [paradise_document(1, zones, zone, 1, 5) for zone in (4, 0, 7, 2)]
    folder = tmp_path_factory.mktemp("suite")
    write_suite("tiny", documents, folder, 1)
    return read_suite(folder)[1]


def files(folder: Path) -> tuple[ResultsFile, ResultsFile]:
    return (
        ResultsFile(folder / "sim.csv", sim.FIELDS),
        ResultsFile(folder / "sim_times.csv", sim.TIME_FIELDS),
    )


@pytest.fixture(scope="module")
def serial(suite, tmp_path_factory):
    """A complete jobs=1 run: (folder, rows, times)."""
    folder = tmp_path_factory.mktemp("serial")
    rows, times = run_tasks(suite, sim.sim_work(), *files(folder), jobs=1, progress=False)
    return folder, rows, times


def test_a_serial_run_has_every_task_in_suite_order(suite, serial):
    """jobs=1: four rows per instance (one per method), in suite order, all verified."""
    folder, rows, times = serial
    assert [r["task"] for r in rows] == [p.name for p in suite for _ in sim.METHODS]
    assert [r["method"] for r in rows] == list(sim.METHODS) * len(suite)
    assert all(r["status"] == "ok" for r in rows)
    assert [(t["task"], t["method"]) for t in times] == [(r["task"], r["method"]) for r in rows]
    assert files(folder)[0].completed().keys() == {p.name for p in suite}


def test_two_processes_give_the_same_results_file(suite, serial, tmp_path):
    """jobs=2 finalizes to the same CSV bytes and rows as jobs=1 (timings aside)."""
    rows, times = run_tasks(suite, sim.sim_work(), *files(tmp_path), jobs=2, progress=False)
    assert (tmp_path / "sim.csv").read_bytes() == (serial[0] / "sim.csv").read_bytes()
    assert rows == serial[1]
    assert [(t["task"], t["method"]) for t in times] == [
        (t["task"], t["method"]) for t in serial[2]
    ]


def test_a_rerun_after_completion_runs_nothing(serial, suite):
    """With every task recorded, neither jobs=1 nor jobs=2 runs a task; the rows are the same."""
    folder, rows, times = serial
    before = (folder / "sim.csv").read_bytes()
    for jobs in (1, 2):
        again = run_tasks(suite, must_not_run, *files(folder), jobs=jobs, progress=False)
        assert again == (rows, times)
    assert (folder / "sim.csv").read_bytes() == before


def test_a_partial_file_resumes_with_only_the_missing_tasks(suite, serial, tmp_path):
    """Tasks already complete are not rerun; the finished file equals the uninterrupted one."""
    results, times = files(tmp_path)
    done = serial[1][: 2 * len(sim.METHODS)]  # the first two instances
    results.append(suite[0].name, done[: len(sim.METHODS)])
    results.append(suite[1].name, done[len(sim.METHODS) :])
    called.clear()
    rows, _ = run_tasks(suite, counting_work, results, times, jobs=1, progress=False)
    assert called == [suite[2].name, suite[3].name]
    assert (tmp_path / "sim.csv").read_bytes() == (serial[0] / "sim.csv").read_bytes()
    assert rows == serial[1]


def test_timings_are_not_duplicated_when_only_results_are_missing(suite, serial, tmp_path):
    """A task timed but not in the results (killed between the two appends) is rerun once."""
    results, times = files(tmp_path)
    for path in suite:
        times.append(path.name, [{"method": m, "seconds": 0.5} for m in sim.METHODS])
    called.clear()
    rows, timings = run_tasks(suite, counting_work, results, times, jobs=1, progress=False)
    assert called == [p.name for p in suite]
    assert rows == serial[1]
    assert len(timings) == len(suite) * len(sim.METHODS)
    assert {t["seconds"] for t in timings} == {"0.5"}


def test_the_progress_bar_goes_to_stderr(serial, suite, tmp_path, capsys):
    """progress=True draws a tqdm bar on stderr (starting from the tasks already done)."""
    lines = (serial[0] / "sim.csv").read_text().splitlines(keepends=True)
    (tmp_path / "sim.csv").write_text("".join(lines[: 1 + 3 * len(sim.METHODS)]))
    run_tasks(suite, sim.sim_work(), *files(tmp_path), jobs=1, progress=True)
    captured = capsys.readouterr()
    assert "3/4" in captured.err and "4/4" in captured.err and captured.out == ""


def test_no_progress_bar_when_every_task_is_done(serial, suite, capsys):
    """Nothing to run: no bar at all (a resumed, complete run prints nothing on stderr)."""
    run_tasks(suite, must_not_run, *files(serial[0]), jobs=1, progress=True)
    assert capsys.readouterr() == ("", "")


def test_a_failure_with_two_jobs_loses_no_finished_task(tmp_path):
    """Every task that ran to completion before run_tasks raised is in the results file."""
    marks = tmp_path / "marks"
    marks.mkdir()
    paths = [tmp_path / name for name in ("bad.json", *(f"g{k}.json" for k in range(6)))]
    results = ResultsFile(tmp_path / "r.csv", ("name", "value"))
    times = ResultsFile(tmp_path / "t.csv", ("method", "seconds"))
    with pytest.raises(ValueError, match="boom"):
        run_tasks(paths, partial(failing_work, marks=marks), results, times, jobs=2)
    finished = {p.name for p in marks.iterdir()}
    assert finished <= set(results.completed())
