"""The ``Examples`` of the main entry points run as written (doctest, from the repository root)."""

from __future__ import annotations

import doctest

import matplotlib
import pytest

import skyhaul_opt as sk
from skyhaul_opt.params import Params

matplotlib.use("Agg")

ENTRY_POINTS = {
    "read_instance": sk.read_instance,
    "solve": sk.solve,
    "Result": sk.Result,
    "verify": sk.verify,
    "Params.from_keywords": Params.from_keywords,
    "read_solution": sk.read_solution,
    "write_solution": sk.write_solution,
    "plan_migration": sk.plan_migration,
    "export_missions": sk.export_missions,
    "write_export": sk.write_export,
    "plot_network": sk.plot_network,
}


@pytest.mark.parametrize("name", sorted(ENTRY_POINTS))
def test_the_examples_run(name, monkeypatch):
    """Each entry point has an Examples section whose every line gives what it shows."""
    monkeypatch.chdir(__import__("pathlib").Path(__file__).resolve().parents[1])
    entry = ENTRY_POINTS[name]
    tests = [
        t for t in doctest.DocTestFinder(recurse=False).find(entry, name, globs={}) if t.examples
    ]
    assert tests, f"{name} has no Examples"
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for test in tests:
        runner.run(test)
    outcome = runner.summarize(verbose=False)
    assert outcome.attempted >= 2 and outcome.failed == 0
