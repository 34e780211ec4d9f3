"""The resumable results CSV: tasks appended whole, torn or short tasks dropped on resume."""

from __future__ import annotations

import csv
import io
import math

import numpy as np
import pytest

from skyhaul_opt.benchmarking.results_file import ResultsFile
from skyhaul_opt.errors import InputError

FIELDS = ("name", "value")
HEADER = "task,task_rows,name,value\n"


def rows_of(task: str, count: int) -> list[dict]:
    return [{"name": f"{task}-{k}", "value": k} for k in range(count)]


def parse(text: str) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(text)))


def test_a_missing_file_has_no_completed_tasks(tmp_path):
    """completed() on a file that does not exist is empty and creates nothing."""
    results = ResultsFile(tmp_path / "r.csv", FIELDS)
    assert results.completed() == {}
    assert not results.path.exists()


def test_append_writes_the_header_then_tagged_rows(tmp_path):
    """The first append creates the file (and folders) with the header; rows carry the task."""
    results = ResultsFile(tmp_path / "deep" / "r.csv", FIELDS)
    results.append("a.json", rows_of("a", 2))
    results.append("b.json", rows_of("b", 1))
    assert results.path.read_text() == (HEADER + "a.json,2,a-0,0\na.json,2,a-1,1\nb.json,1,b-0,0\n")
    done = results.completed()
    assert list(done) == ["a.json", "b.json"]
    assert done["a.json"] == [
        {"task": "a.json", "task_rows": "2", "name": "a-0", "value": "0"},
        {"task": "a.json", "task_rows": "2", "name": "a-1", "value": "1"},
    ]


def test_a_torn_last_line_is_dropped_on_resume(tmp_path):
    """A last line without its newline (a write cut short) is removed; its task is not done."""
    results = ResultsFile(tmp_path / "r.csv", FIELDS)
    results.append("a.json", rows_of("a", 2))
    with open(results.path, "a") as stream:
        stream.write("b.json,1,b-0,")  # torn: no newline
    assert list(results.completed()) == ["a.json"]
    assert results.path.read_text() == HEADER + "a.json,2,a-0,0\na.json,2,a-1,1\n"
    results.append("b.json", rows_of("b", 1))
    assert list(results.completed()) == ["a.json", "b.json"]


def test_a_torn_line_that_looks_complete_is_still_dropped(tmp_path):
    """Even a whole row missing only its newline is dropped (its task is rerun)."""
    results = ResultsFile(tmp_path / "r.csv", FIELDS)
    results.append("a.json", rows_of("a", 1))
    with open(results.path, "a") as stream:
        stream.write("b.json,1,b-0,0")
    assert list(results.completed()) == ["a.json"]


def test_a_task_with_fewer_rows_than_announced_is_dropped(tmp_path):
    """A task whose rows are fewer than its task_rows is removed from the file on resume."""
    path = tmp_path / "r.csv"
    path.write_text(HEADER + "a.json,3,a-0,0\na.json,3,a-1,1\nb.json,1,b-0,0\n")
    results = ResultsFile(path, FIELDS)
    assert list(results.completed()) == ["b.json"]
    assert path.read_text() == HEADER + "b.json,1,b-0,0\n"


def test_a_task_appended_twice_is_dropped_then_rerun_cleanly(tmp_path):
    """More rows than announced is not complete either; after repair one append completes it."""
    results = ResultsFile(tmp_path / "r.csv", FIELDS)
    results.append("a.json", rows_of("a", 2))
    results.append("a.json", rows_of("a", 2))
    assert results.completed() == {}
    results.append("a.json", rows_of("a", 2))
    assert len(results.completed()["a.json"]) == 2


def test_finalize_orders_rows_by_the_given_task_order(tmp_path):
    """finalize rewrites the file in task order (rows of a task kept in their order)."""
    results = ResultsFile(tmp_path / "r.csv", FIELDS)
    for task, count in (("c.json", 1), ("a.json", 2), ("b.json", 1)):
        results.append(task, rows_of(task[0], count))
    rows = results.finalize(["a.json", "b.json", "c.json"])
    assert [(r["task"], r["name"]) for r in rows] == [
        ("a.json", "a-0"),
        ("a.json", "a-1"),
        ("b.json", "b-0"),
        ("c.json", "c-0"),
    ]
    assert results.path.read_text() == (
        HEADER + "a.json,2,a-0,0\na.json,2,a-1,1\nb.json,1,b-0,0\nc.json,1,c-0,0\n"
    )
    assert parse(results.path.read_text()) == rows


def test_finalize_is_independent_of_completion_order(tmp_path):
    """Two files filled in different orders finalize to the same bytes."""
    first = ResultsFile(tmp_path / "1.csv", FIELDS)
    second = ResultsFile(tmp_path / "2.csv", FIELDS)
    tasks = [f"t{k}.json" for k in range(5)]
    for task in tasks:
        first.append(task, rows_of(task, 2))
    for task in reversed(tasks):
        second.append(task, rows_of(task, 2))
    first.finalize(tasks)
    second.finalize(tasks)
    assert first.path.read_bytes() == second.path.read_bytes()


def test_a_file_with_other_columns_is_an_input_error(tmp_path):
    """Resuming into a CSV written by another benchmark (other header) is refused, untouched."""
    path = tmp_path / "r.csv"
    original = "task,task_rows,name,other\na.json,1,x,y\n"
    path.write_text(original)
    with pytest.raises(InputError) as caught:
        ResultsFile(path, FIELDS).completed()
    assert caught.value.source == str(path) and caught.value.path == "header"
    assert "use another out=FOLDER" in caught.value.problem
    assert path.read_text() == original


def test_values_round_trip(tmp_path):
    """Floats are written with repr (exact), None as empty, bools as true/false."""
    values = [0.1, 1 / 3, 1e-300, 2.5e17, -0.0, math.inf, 7, None, True, False, 'a, "b"']
    results = ResultsFile(tmp_path / "r.csv", FIELDS)
    results.append("a.json", [{"name": str(k), "value": v} for k, v in enumerate(values)])
    read = [r["value"] for r in results.completed()["a.json"]]
    assert read == [
        "0.1",
        "0.3333333333333333",
        "1e-300",
        "2.5e+17",
        "-0.0",
        "inf",
        "7",
        "",
        "true",
        "false",
        'a, "b"',
    ]
    for value, text in zip(values[:6], read, strict=False):
        assert float(text) == value


def test_missing_fields_are_empty_and_extra_keys_ignored(tmp_path):
    """A row without a field writes an empty cell; keys that are not fields are not written."""
    results = ResultsFile(tmp_path / "r.csv", FIELDS)
    results.append("a.json", [{"name": "x", "junk": 1}])
    assert results.path.read_text() == HEADER + "a.json,1,x,\n"


def test_numpy_scalars_round_trip(tmp_path):
    """numpy float and int scalars are written as plain numbers."""
    results = ResultsFile(tmp_path / "r.csv", FIELDS)
    results.append("a.json", [{"name": "f", "value": np.float64(0.5)}])
    assert results.completed()["a.json"][0]["value"] == "0.5"


def test_an_empty_existing_file_is_treated_as_new(tmp_path):
    """A zero-byte results file (e.g. `touch`) gets a header before the first rows."""
    path = tmp_path / "r.csv"
    path.write_text("")
    results = ResultsFile(path, FIELDS)
    assert results.completed() == {}
    results.append("a.json", rows_of("a", 1))
    assert list(results.finalize(["a.json"])) == [
        {"task": "a.json", "task_rows": "1", "name": "a-0", "value": "0"}
    ]
