"""The subcommand registry: every command is listed, and running one imports only its module."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from skyhaul_opt.cli import build_parser, main
from skyhaul_opt.cli.registry import COMMANDS

ROOT = Path(__file__).resolve().parents[2]
MODULES = sorted(
    path.stem for path in (ROOT / "skyhaul_opt" / "cli").glob("*.py") if path.stem != "__init__"
)


def test_every_listed_command_has_a_module_and_every_subcommand_module_is_listed():
    """The registry and the modules with a ``register`` function name the same commands."""
    with_register = {
        name
        for name in MODULES
        if "\ndef register(" in (ROOT / "skyhaul_opt" / "cli" / f"{name}.py").read_text()
    }
    assert {name.replace("-", "_") for name in COMMANDS} == with_register


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_a_named_command_gets_its_full_parser_with_the_registry_help_line(name, capsys):
    """``skyhaul NAME --help`` shows the command's own options, not the placeholder's."""
    with pytest.raises(SystemExit) as stop:
        main([name, "--help"])
    assert stop.value.code == 0
    shown = capsys.readouterr().out
    assert shown.startswith(f"usage: skyhaul {name}")
    assert "positional arguments" in shown or "options" in shown
    listing = build_parser([name])._subparsers._group_actions[0]  # type: ignore[union-attr]
    helps = {action.dest: action.help for action in listing._choices_actions}
    assert helps == COMMANDS


def test_the_top_level_help_lists_every_command_with_its_help_line(capsys):
    """``skyhaul --help`` lists all commands without importing any of them."""
    with pytest.raises(SystemExit):
        main(["--help"])
    shown = " ".join(capsys.readouterr().out.split())
    for name, summary in COMMANDS.items():
        assert f"{name} {' '.join(summary.split())}" in shown


def test_a_misspelt_command_is_one_line_naming_the_choices(capsys):
    """An unknown command exits 2 with one line that lists the real ones."""
    with pytest.raises(SystemExit) as stop:
        main(["sovle", "x.json"])
    assert stop.value.code == 2
    error = capsys.readouterr().err.strip()
    assert "\n" not in error and "invalid choice: 'sovle'" in error and "solve" in error


def test_verify_imports_neither_matplotlib_nor_the_migration_planner(tmp_path):
    """A command loads only its own dependencies (the reason for the lazy registry)."""
    instance = ROOT / "instances" / "paper" / "exp1-near.json"
    solution = tmp_path / "solution.json"
    assert main(["solve", str(instance), "--method", "min-drone", "-o", str(solution)]) == 0
    script = (
        "import sys\n"
        "from skyhaul_opt.cli import main\n"
        "code = main(['verify', sys.argv[1], sys.argv[2]])\n"
        "heavy = [m for m in ('matplotlib', 'networkx', 'skyhaul_opt.migration',"
        " 'skyhaul_opt.adaptation', 'skyhaul_opt.benchmarking') if m in sys.modules]\n"
        "print(code, heavy)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script, str(instance), str(solution)],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert done.stdout.strip().splitlines()[-1] == "0 []", done.stderr
