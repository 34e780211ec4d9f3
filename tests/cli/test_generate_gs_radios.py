"""``skyhaul generate --gs-radios RULE``: the finite-GS paradise suites from the command line.

The runs call :func:`skyhaul_opt.cli.main` (what the console script runs) in this process, to
save the executable's start-up; each generating run costs about 1.5 s.
"""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import pytest

from skyhaul_opt.cli import main

ROOT = Path(__file__).resolve().parents[2]


def run(capsys, *args: str) -> tuple[int, str, str]:
    """``skyhaul ARGS`` in this process: (exit code, stdout, stderr)."""
    try:
        code = main(list(args))
    except SystemExit as stop:
        code = stop.code
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def assert_one_line_error(err: str, *fragments: str) -> None:
    """``err`` is a single line, no traceback, holding every fragment."""
    assert len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in err, (fragment, err)


@pytest.mark.parametrize(
    ("rule", "problem"),
    [
        ("lots", "must be unlimited, enough, enough+K or N"),
        ("", "must be unlimited, enough, enough+K or N"),
        ("enough+0", "K in enough+K must lie in 1..63"),
        ("enough+x", "must be unlimited, enough, enough+K or N"),
        ("0", "N must lie in 1..64"),
        ("-2", "must be unlimited, enough, enough+K or N"),
        ("65", "N must lie in 1..64"),
        ("9" * 5000, "N must lie in 1..64"),
    ],
)
def test_bad_rule_text_is_one_line_naming_the_option_exit_2(capsys, tmp_path, rule, problem):
    """A bad rule ends the run at parse time: exit 2, one line naming --gs-radios and why."""
    code, out, err = run(
        capsys, "generate", "paradise", "--out", str(tmp_path / "x"), f"--gs-radios={rule}"
    )
    assert code == 2 and out == ""
    assert_one_line_error(err, "argument --gs-radios: ", problem)
    assert list(tmp_path.iterdir()) == []


def test_small_refuses_the_option(capsys, tmp_path):
    """generate small --gs-radios: exit 2, one line naming --gs-radios, nothing written."""
    code, out, err = run(
        capsys, "generate", "small", "--out", str(tmp_path / "s"), "--gs-radios", "enough"
    )
    assert code == 2 and out == ""
    assert_one_line_error(err, "--gs-radios", "paradise suites only", "'small'")
    assert list(tmp_path.iterdir()) == []


def test_a_rule_needing_more_radios_than_the_format_allows_writes_nothing(capsys, tmp_path):
    """enough+55 gives some 20-application draw more than 64 GS radios: exit 2, no files."""
    code, out, err = run(
        capsys, "generate", "paradise", "--out", str(tmp_path / "e"), "--gs-radios", "enough+55"
    )
    assert code == 2 and out == ""
    assert_one_line_error(err, "--gs-radios", "enough+55 gives", "more than 64")
    assert list(tmp_path.iterdir()) == []


def test_paradise_with_a_registered_rule_is_that_suite(capsys, tmp_path, monkeypatch):
    """paradise --gs-radios enough+1 writes the committed paradise-enough1 suite, byte for byte.

    The suite is named after the rule, and the manifest's command is the registered suite's.
    """
    monkeypatch.chdir(tmp_path)
    out = "instances/paradise-enough1"
    code, stdout, err = run(capsys, "generate", "paradise", "--out", out, "--gs-radios", "enough+1")
    assert code == 0, err
    assert stdout.startswith("420 instances of paradise-enough1 (seed 1) written")
    committed = ROOT / out
    fresh = tmp_path / out
    assert sorted(p.name for p in fresh.iterdir()) == sorted(p.name for p in committed.iterdir())
    for path in fresh.iterdir():
        assert path.read_bytes() == (committed / path.name).read_bytes(), path.name
    manifest = json.loads((fresh / "suite.json").read_text())
    assert manifest["command"] == f"skyhaul generate paradise-enough1 --out {out} --seed 1"


def test_an_unregistered_rule_names_the_suite_and_its_command_regenerates_it(
    capsys, tmp_path, monkeypatch
):
    """--gs-radios 4: suite paradise-gs4, 4 GS radios each; running its command changes nothing."""
    monkeypatch.chdir(tmp_path)
    code, _, err = run(
        capsys, "generate", "paradise", "--out", "g4", "--seed", "3", "--gs-radios", "4"
    )
    assert code == 0, err
    manifest = json.loads((tmp_path / "g4" / "suite.json").read_text())
    assert manifest["suite"] == "paradise-gs4" and manifest["seed"] == 3
    assert manifest["command"] == "skyhaul generate paradise --gs-radios 4 --out g4 --seed 3"
    first = json.loads((tmp_path / "g4" / manifest["instances"][0]).read_text())
    assert first["name"] == "paradise-gs4-z01-t01-a05"
    assert first["ground_station"] == {"radios": 4}
    before = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in (tmp_path / "g4").iterdir()}
    argv = shlex.split(manifest["command"])
    assert argv[:2] == ["skyhaul", "generate"]
    code, _, err = run(capsys, *argv[1:])
    assert code == 0, err
    after = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in (tmp_path / "g4").iterdir()}
    assert after == before


def test_each_committed_finite_suite_manifest_command_is_its_regeneration():
    """Every committed finite-GS suite.json names its suite, seed 1 and the command writing it."""
    for suite in ("paradise-enough", "paradise-enough1", "paradise-enough2"):
        manifest = json.loads((ROOT / "instances" / suite / "suite.json").read_text())
        assert manifest["suite"] == suite and manifest["seed"] == 1
        assert manifest["command"] == f"skyhaul generate {suite} --out instances/{suite} --seed 1"
        assert len(manifest["instances"]) == 420
        assert manifest["instances"][0] == f"{suite}-z01-t01-a05.json"


def test_the_help_lists_the_variants_and_the_option(capsys):
    """generate --help names the three finite suites and documents --gs-radios RULE."""
    with pytest.raises(SystemExit) as stop:
        main(["generate", "--help"])
    assert stop.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    for suite in ("paradise-enough", "paradise-enough1", "paradise-enough2"):
        assert suite in text
    assert "--gs-radios RULE" in text and "enough+K" in text
