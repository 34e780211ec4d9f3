"""``skyhaul solve``'s flags are generated from each method's ``Params``, and only those apply."""

from __future__ import annotations

import contextlib
import io
import json
import re
from pathlib import Path

import pytest

from skyhaul_opt.cli import main
from skyhaul_opt.methods import DEFAULT_METHOD, METHODS
from skyhaul_opt.params import flag_of, flat_fields
from skyhaul_opt.workload import WorkLimits

ROOT = Path(__file__).resolve().parents[2]
EXP1 = str(ROOT / "instances" / "paper" / "exp1-near.json")
COMMON = {"-h", "--help", "--method", "-o", "--output", "--target-lambda", "--quiet", "--params",
          "--pareto"} | {"--" + n.replace("_", "-") for n in WorkLimits.names()}  # fmt: skip


def _run(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(argv))
        except SystemExit as exit_:
            code = exit_.code
    return code, out.getvalue(), err.getvalue()


def _help_flags(*argv: str) -> set[str]:
    code, text, _ = _run("solve", *argv, "--help")
    assert code == 0
    return set(re.findall(r"^\s{2}(-{1,2}[a-z][a-z-]*)", text, flags=re.M)) | set(
        re.findall(r", (--[a-z][a-z-]*)", text)
    )


@pytest.mark.parametrize("method", sorted(METHODS))
def test_help_lists_exactly_the_methods_flags(method):
    """``skyhaul solve --method M --help`` shows M's parameter flags and the common ones only."""
    own = {flag_of(item) for _, item in flat_fields(METHODS[method].params)}
    assert _help_flags("--method", method) == own | COMMON


def test_plain_help_shows_the_default_methods_flags():
    """``skyhaul solve --help`` (no --method) is the default method's help, and says so."""
    own = {flag_of(item) for _, item in flat_fields(METHODS[DEFAULT_METHOD].params)}
    assert _help_flags() == own | COMMON
    assert f"those of --method {DEFAULT_METHOD}" in _run("solve", "--help")[1]


def test_every_parameter_has_a_flag_that_sets_it(tmp_path):
    """Each field of each Params class is a flag of its method; giving it reaches the run.

    Checked on the solution file's parameter record of two methods, and on the parser for all.
    """
    from skyhaul_opt.cli import build_parser

    checked = 0
    for name, entry in METHODS.items():
        parser = build_parser(["solve", "x.json", "--method", name])
        flags = {f for action in parser._subparsers._group_actions[0].choices["solve"]._actions
                 for f in action.option_strings}  # fmt: skip
        for _, item in flat_fields(entry.params):
            assert flag_of(item) in flags, (name, item.name)
            checked += 1
    assert checked >= 30
    out = tmp_path / "s.json"
    code, _, _ = _run("solve", EXP1, "--yaw-step", "7.5", "--no-refine", "--quiet", "-o", str(out))
    assert code == 0
    parameters = json.loads(out.read_text())["parameters"]
    assert parameters["yaw_step_deg"] == 7.5 and parameters["refine"] is False


def test_a_parameter_file_sets_parameters_and_flags_win(tmp_path):
    """``--params FILE`` sets parameters by name (the grid's nested too); a flag overrides it."""
    params = tmp_path / "p.json"
    params.write_text(json.dumps({"grid": {"ring_step_m": 40}, "yaw_count": 4, "time_limit": 30}))
    out = tmp_path / "s.json"
    argv = ["solve", EXP1, "--method", "milp", "--quiet", "-o", str(out)]
    code, _, err = _run(*argv, "--params", str(params), "--yaws", "5")
    assert code == 0, err
    grid = json.loads(out.read_text())["parameters"]["grid"]
    assert grid["ring_step_m"] == 40 and grid["yaw_count"] == 5


@pytest.mark.parametrize(
    ("document", "message"),
    [
        ({"ring_step": 3}, r"p\.json: ring_step: is not a parameter of TwoStepParams"),
        ({"yaw_step_deg": 0}, r"p\.json: yaw_step_deg: must be > 0, got 0"),
        ([1, 2], r"p\.json: must be a JSON object of parameters by name"),
    ],
)
def test_a_bad_parameter_file_is_one_line_naming_the_file(tmp_path, document, message):
    """A parameter file that is not an object, names no parameter, or holds a bad value."""
    params = tmp_path / "p.json"
    params.write_text(json.dumps(document))
    code, _, err = _run("solve", EXP1, "--params", str(params))
    assert code == 2 and re.search(message, err) and err.count("\n") == 1, err


def test_a_flag_of_another_method_is_refused():
    """A parameter flag another method has is refused with one line naming it."""
    code, _, err = _run("solve", EXP1, "--method", "min-drone", "--yaw-step", "2")
    assert (
        code == 2 and err.strip() == "<argument>: --yaw-step: does not apply to --method min-drone"
    )
