"""One method through the verifier (run_method), the gap arithmetic, and the provenance line."""

from __future__ import annotations

import copy
import math
import re
import shutil
import subprocess
import time
from pathlib import Path

import pytest

from skyhaul_opt import __version__
from skyhaul_opt.benchmarking import provenance as provenance_module
from skyhaul_opt.benchmarking import tasks
from skyhaul_opt.benchmarking.gap import _gap
from skyhaul_opt.benchmarking.provenance import code_version, commit, provenance
from skyhaul_opt.benchmarking.tasks import MethodRun, run_method
from skyhaul_opt.errors import InputError
from skyhaul_opt.instance import instance_from_document

ROOT = Path(tasks.__file__).resolve().parents[2]


def test_a_successful_run_records_the_verifiers_figures(paper_instances):
    """run_method: status ok, the configuration, its relays, lambda and satisfaction."""
    begin = time.perf_counter()
    run = run_method(paper_instances["exp1-near"], "min-drone")
    wall = time.perf_counter() - begin
    assert run.status == "ok" and run.configuration is not None
    assert run.relays == run.configuration.relay_count == 0
    assert run.lam == pytest.approx(0.8982, abs=1e-4)
    assert 0 < run.satisfaction <= 1 and run.seconds <= wall
    assert isinstance(run.statistics, dict)


def test_an_infeasible_instance_is_recorded_as_infeasible(base_document):
    """A session no configuration can serve: status infeasible, no figures, no exception."""
    document = copy.deepcopy(base_document)
    document["applications"][1]["demand_mbps"] = 1200
    run = run_method(instance_from_document(document), "two-step", 1.0)
    assert run == MethodRun("two-step", "infeasible", run.seconds)


def test_other_toolkit_errors_are_recorded_with_their_type(paper_instances, monkeypatch):
    """A SkyhaulError that is not 'infeasible' (exit code 3) is 'error (<type>)'."""

    def broken(*args, **kwargs):
        raise InputError("<argument>", "--option", "bad")

    monkeypatch.setattr(tasks, "solve", broken)
    run = run_method(paper_instances["exp1-near"], "two-step", 1.0)
    assert run.status == "error (InputError)" and run.relays is None


def test_the_gap_arithmetic():
    """Gap = relays - MILP relays; % of the MILP's; infinite when the MILP needs none."""
    milp = MethodRun("milp", "ok", 0.0, relays=4)
    assert _gap(MethodRun("a", "ok", 0.0, relays=5), milp) == (1, 25.0, False)
    assert _gap(MethodRun("a", "ok", 0.0, relays=4), milp) == (0, 0.0, True)
    zero = MethodRun("milp", "ok", 0.0, relays=0)
    assert _gap(MethodRun("a", "ok", 0.0, relays=0), zero) == (0, 0.0, True)
    assert _gap(MethodRun("a", "ok", 0.0, relays=2), zero) == (2, math.inf, False)
    assert _gap(MethodRun("a", "infeasible", 0.0), milp) == (None, None, None)
    assert _gap(MethodRun("a", "ok", 0.0, relays=3), MethodRun("milp", "x", 0.0)) == (
        None,
        None,
        None,
    )


def test_provenance_names_version_commit_date_cores_and_python():
    """The provenance line: package version, commit, ISO date, cores, Python and its version."""
    line = provenance()
    code = rf"(skyhaul_opt {re.escape(__version__)}, commit \S+|installed package skyhaul_opt \S+)"
    assert re.fullmatch(code + r", \d{4}-\d{2}-\d{2}, \d+ cores, \w+ \d+\.\d+\.\d+\S*", line)


def test_commit_outside_a_repository_is_none(tmp_path):
    """commit() of a folder that is not a git checkout is None (no 'unknown' placeholder)."""
    assert commit(tmp_path) is None


def test_a_package_folder_not_tracked_by_the_surrounding_repository_has_no_commit(tmp_path):
    """A package installed into a venv inside some other git repository is not that commit."""
    if shutil.which("git") is None:
        pytest.skip("no git")
    subprocess.run(["git", "init", "-q", str(tmp_path)], check=True)
    package = tmp_path / ".venv" / "site-packages" / "skyhaul_opt"
    package.mkdir(parents=True)
    (package / "__init__.py").write_text("")
    assert commit(package) is None
    assert provenance(package).startswith(f"installed package skyhaul_opt {__version__}, ")


def test_without_a_checkout_the_report_says_installed_package_and_version(tmp_path):
    """No git checkout: 'installed package skyhaul_opt X.Y.Z', never 'commit unknown'."""
    line = provenance(tmp_path)
    assert line.startswith(f"installed package skyhaul_opt {__version__}, ")
    assert "unknown" not in line and "commit" not in line


def test_without_git_at_all_the_report_says_installed_package(monkeypatch):
    """git missing from PATH (OSError from the helper): the installed-package line too."""

    def no_git(*args, **kwargs):
        raise FileNotFoundError("git")

    monkeypatch.setattr(provenance_module.subprocess, "run", no_git)
    assert code_version() == f"installed package skyhaul_opt {__version__}"


def test_in_a_checkout_the_report_names_version_and_commit(monkeypatch):
    """A checkout: 'skyhaul_opt X.Y.Z, commit <hash>' (-dirty with local changes)."""
    answers = {"ls-files": "__init__.py", "rev-parse": "abc1234", "status": " M x.py"}
    monkeypatch.setattr(provenance_module, "_git", lambda where, *args: answers[args[0]])
    assert code_version() == f"skyhaul_opt {__version__}, commit abc1234-dirty"
    answers["status"] = ""
    assert code_version() == f"skyhaul_opt {__version__}, commit abc1234"


def test_provenance_records_the_commit_of_the_package_wherever_it_runs(tmp_path, monkeypatch):
    """From a folder outside the repository, the report still names the package's commit."""
    expected = commit(ROOT / "skyhaul_opt")
    if expected is None:
        pytest.skip("the package is not in a git checkout")
    monkeypatch.chdir(tmp_path)
    assert provenance().startswith(f"skyhaul_opt {__version__}, commit {expected}, ")


def test_a_method_that_finds_nothing_is_not_called_infeasible(paper_instances):
    """A MILP stopped before any incumbent is 'no solution': the instance is not infeasible."""
    options = {"time_limit": 1e-3, "threads": 1, "seeds": (), "auto_seed": False}
    run = run_method(paper_instances["exp1-far"], "milp", 1.0, options)
    assert run.status in ("no solution", "ok")
    assert run.status != "infeasible"
