"""``skyhaul bench sim SUITE --only PATTERN``: a partial run that a later run completes."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from skyhaul_opt.suites.paradise import make_zones

from .test_bench_commands import assert_one_line_error, in_process, tiny_suite


@pytest.fixture(scope="module")
def suite(tmp_path_factory) -> Path:
    """Three 5-application paradise instances of zones 1-3 (a fraction of a second each)."""
    return tiny_suite(tmp_path_factory.mktemp("suite"), make_zones(1), 3)


def _instances(out: Path) -> list[str]:
    with (out / "sim.csv").open(newline="") as handle:
        return sorted({row["instance"] for row in csv.DictReader(handle)})


def test_only_runs_the_matching_instances_and_a_later_run_adds_the_rest(suite, tmp_path, capsys):
    """--only z02 runs one of three instances; the report says 1 of 3; a plain run adds two."""
    out = tmp_path / "out"
    first = in_process(capsys, "bench", "sim", suite, "--out", out, "--quiet", "--only", "*z02*")
    assert first.returncode == 0, first.stderr
    assert _instances(out) == ["paradise-z02-t01-a05"]
    report = (out / "sim_report.md").read_text()
    assert "1 instances (3 in the suite)" in report
    assert "--only '*z02*'" in report
    again = in_process(capsys, "bench", "sim", suite, "--out", out, "--quiet", "--only", "*z02*")
    assert again.returncode == 0 and "nothing to compute: 1 of 3 tasks" in again.stdout
    rest = in_process(capsys, "bench", "sim", suite, "--out", out, "--quiet")
    assert rest.returncode == 0, rest.stderr
    assert len(_instances(out)) == 3


@pytest.mark.parametrize(
    ("extra", "problem"),
    [(["--only", " "], "empty pattern"), (["--only", "*", "--fresh"], "not with --fresh")],
)
def test_only_refuses_what_it_cannot_do(suite, tmp_path, capsys, extra, problem):
    """An empty pattern, or --only with --fresh: one line naming --only, exit 2, nothing run."""
    out = tmp_path / "out"
    result = in_process(capsys, "bench", "sim", suite, "--out", out, *extra)
    assert_one_line_error(result, "--only", problem)
    assert not (out / "sim.csv").exists()


def test_fresh_replaces_results_in_an_older_format(suite, tmp_path, capsys):
    """--fresh over a CSV with other columns (an older version's) runs and replaces it."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "sim.csv").write_text("task,task_rows,instance,apps,method,status\n")
    result = in_process(capsys, "bench", "sim", suite, "--out", out, "--quiet", "--fresh")
    assert result.returncode == 0, result.stderr
    assert len(_instances(out)) == 3
