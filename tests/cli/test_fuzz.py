"""Fuzz the command line: mutated documents and options, through ``skyhaul_opt.cli.main``.

Issue 10, item 9. Hypothesis draws cases (a seed document of the repository, a command, and
one to three mutations: deleted keys, other types, extreme and non-finite numbers, duplicated
elements and keys, colliding ids, deep nesting, truncated or bit-flipped text, a byte-order
mark; or one command-line option set to a bad value) and ``fuzz_harness.run_case`` runs each
in-process in its own temporary folder. Every case must end with exit 0, 1, 2 or 3 (4 for a
plan that fails its safety check) within the time and memory budget, print one line on stderr
for exit 2, raise no exception out of ``main``, leak no warning and change no file when it
fails; input that is certainly bad (invalid JSON, a non-finite number, an option outside its
range) must exit 2.

The draw is derandomized and there is no example database, so every run tries the same
cases. Shrinking is off (a hang would cost the budget at every step); instead a failure is
reduced to its fewest mutations and reported with the command and the document diff. The same
cases at scale: ``python benchmarks/fuzz.py``.
"""

from __future__ import annotations

import importlib.util
import sys
import warnings
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, example, given, settings


def _load_harness():
    """Import tests/cli/fuzz_harness.py by path (pytest runs with --import-mode=importlib)."""
    name = "skyhaul_fuzz_harness"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, Path(__file__).with_name("fuzz_harness.py"))
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


fuzz = _load_harness()
Case = fuzz.Case

#: per case; the slowest valid case here takes about 2 s on the 2-core reference machine
BUDGET_S = 10.0
#: examples per document kind: 300 cases in all, about a minute
EXAMPLES = {"instance": 80, "solution": 40, "plan": 30, "profile": 35, "csv": 35, "option": 80}


def fuzz_settings(kind: str) -> settings:
    """Reproducible hypothesis settings for ``kind``: fixed draw, no database, no shrinking."""
    return settings(
        max_examples=EXAMPLES[kind],
        derandomize=True,
        database=None,
        deadline=None,
        phases=(Phase.explicit, Phase.generate),
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
        print_blob=False,
    )


def check_contract(case) -> None:
    """Run ``case``; on a breach, fail with the reduced case's class and reproducer."""
    outcome = fuzz.run_case(case, seconds=BUDGET_S)
    if outcome.failure:
        reduced, again = fuzz.reduce(case, outcome, seconds=BUDGET_S)
        pytest.fail(f"{again.label}\n{fuzz.describe(reduced, again)}", pytrace=False)


# Explicit examples run first: cases of issue 10 and ones benchmarks/fuzz.py found (2026-12-15).


@fuzz_settings("instance")
@given(case=fuzz.case_strategy("instance"))
@example(case=Case("instance", "exp1-near", "solve steiner-mst", (("collide_id", 1),)))  # id R1
@example(case=Case("instance", "exp1-near", "solve two-step", (("set_number", 183),)))  # radios 1
def test_mutated_instances_keep_the_cli_contract(case):
    """Mutated instances through solve (every cheap method, a tiny MILP), verify, plot, migrate."""
    check_contract(case)


@fuzz_settings("solution")
@given(case=fuzz.case_strategy("solution"))
def test_mutated_solutions_keep_the_cli_contract(case):
    """Mutated solution files through verify, plot, migrate and the MILP's --seed."""
    check_contract(case)


@fuzz_settings("plan")
@given(case=fuzz.case_strategy("plan"))
@example(case=Case("plan", "exp3-swap", "export-mission wpl", (("set_number", 2575157239),)))
def test_mutated_plans_keep_the_cli_contract(case):
    """Mutated migration plans through export-mission (plan and WPL, ArduPilot and PX4)."""
    check_contract(case)


@fuzz_settings("profile")
@given(case=fuzz.case_strategy("profile"))
def test_mutated_profiles_keep_the_cli_contract(case):
    """Mutated radio profiles, referenced by an instance's {"file": ...} and by capacity sample."""
    check_contract(case)


@fuzz_settings("csv")
@given(case=fuzz.case_strategy("csv"))
@example(
    case=Case(
        "csv",
        "sample-thin",
        "capacity fit --plot",
        (("csv_keep_rows", 2507600352), ("csv_rename_header", 824459284)),
    )
)
def test_mutated_measurement_csvs_keep_the_cli_contract(case):
    """Mutated measurement CSVs through capacity fit, with and without --plot."""
    check_contract(case)


@fuzz_settings("option")
@given(case=fuzz.case_strategy("option"))
@example(case=Case("option", "solve maxcap --yaw-step", "", (), 602730855))  # -0
@example(case=Case("option", "export-mission --start-utc", "", (), 4008773450))  # year 9999
def test_bad_option_values_keep_the_cli_contract(case):
    """One option of a valid command set to a bad value: non-finite, out of range, wrong name."""
    check_contract(case)


# The harness itself: each contract breach is detected, and a clean run is not flagged.


def _clean(argv):
    print("skyhaul: bad input: one line", file=sys.stderr)
    return 2


def _raises(argv):
    raise KeyError("boom")


def _spins(argv):
    while True:
        pass


def _writes_then_fails(argv):
    Path("out.json").write_text("{}")
    print("one line", file=sys.stderr)
    return 2


def _two_lines(argv):
    print("first\nsecond", file=sys.stderr)
    return 2


def _warns(argv):
    warnings.warn("overflow encountered", RuntimeWarning, stacklevel=1)
    return 0


def _exit_5(argv):
    return 5


def _allocates(argv):
    return len(bytearray(8 << 30))


def _leaves_temporary(argv):
    Path(".out.json.abc.tmp.json").write_text("{}")
    return 0


@pytest.mark.parametrize(
    ("entry", "expected"),
    [
        (_clean, ""),
        (_raises, "traceback"),
        (_spins, "hang"),
        (_allocates, "memory"),
        (_writes_then_fails, "partial output"),
        (_leaves_temporary, "partial output"),
        (_exit_5, "wrong exit code"),
        (_two_lines, "multi-line stderr"),
        (_warns, "warning leaked"),
    ],
)
def test_the_harness_detects_each_breach(tmp_path, entry, expected):
    """run_argv classifies a fake entry point's traceback, hang, memory, writes and output."""
    outcome, _, _ = fuzz.run_argv(
        ["solve"], tmp_path, seconds=0.5, memory_bytes=512 << 20, entry=entry
    )
    assert outcome.failure == expected, outcome


def test_cases_are_reproducible_from_their_token():
    """A case read back from its token builds the same files and argv, byte for byte."""
    import random

    rng = random.Random(7)
    bank = fuzz.seed_bank()
    for _ in range(50):
        case = fuzz.random_case(rng)
        again = fuzz.Case.from_token(case.token())
        assert again == case
        assert bank.prepare(again) == bank.prepare(case)
