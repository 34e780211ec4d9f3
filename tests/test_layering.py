"""Imports flow one way: no module imports from a higher layer than its own.

The layers, lowest first, are those of the README's data flow. A module may import from its own
layer and the layers below. The package's ``__init__`` (the public facade) re-exports from every
layer and is not in any; ``from skyhaul_opt import __version__`` is allowed everywhere.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "skyhaul_opt"
LAYERS: list[set[str]] = [
    {"errors", "limits", "logs", "validation", "fileio", "safe_output", "geometry", "params"},
    {"capacity"},
    {"instance"},
    {"configuration", "workload", "bounds"},
    {"margins", "verifier"},
    {"mip", "plotting"},  # generic MILP plumbing; maps and capacity pictures
    {"heuristics"},
    {"formulations"},  # the MILP windows and the convex reference use heuristics' pieces
    {"statistics", "method_runs", "methods"},
    {"result", "solving"},
    {"tradeoff", "suites", "migration", "missions"},
    {"adaptation"},  # the control loop: solves, verifies, migrates
    {"benchmarking"},
    {"cli", "__main__"},
]
LAYER = {unit: k for k, units in enumerate(LAYERS) for unit in units}


def _unit(module: str) -> str | None:
    """The top-level unit of ``skyhaul_opt.x.y`` (``x``), ``None`` for the facade itself."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def _imports(path: Path) -> list[tuple[int, str]]:
    """(line, unit) of every skyhaul_opt unit the file imports."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module == "skyhaul_opt":
                # submodules imported by name (limits) are units; __version__ is a constant
                found += [(node.lineno, a.name) for a in node.names if a.name != "__version__"]
            elif node.module.startswith("skyhaul_opt."):
                found.append((node.lineno, _unit(node.module)))
        elif isinstance(node, ast.Import):
            found += [
                (node.lineno, _unit(a.name))
                for a in node.names
                if a.name.startswith("skyhaul_opt.")
            ]
    return found


def test_every_unit_is_in_a_layer():
    """Each top-level module and subpackage of skyhaul_opt is placed in exactly one layer."""
    units = {p.stem for p in PACKAGE.glob("*.py")} | {
        p.parent.name for p in PACKAGE.glob("*/__init__.py")
    }
    assert units - {"__init__"} == set(LAYER)
    assert sum(len(units) for units in LAYERS) == len(LAYER)


def test_no_import_goes_up_a_layer():
    """Walks every module's imports (also those inside functions) against the layers."""
    upward, checked = [], 0
    for path in sorted(PACKAGE.rglob("*.py")):
        relative = path.relative_to(PACKAGE)
        if relative == Path("__init__.py"):
            continue
        own = relative.parts[0].removesuffix(".py")
        for line, unit in _imports(path):
            checked += 1
            if unit in LAYER and LAYER[unit] > LAYER[own]:
                upward.append(f"{relative}:{line} ({own}) imports {unit}")
    assert upward == []
    assert checked > 500  # the walk saw the package's imports


def test_migration_does_not_import_the_formulations():
    """The migration's colouring uses the generic MILP wing, not the DCR formulation."""
    for path in (PACKAGE / "migration").rglob("*.py"):
        assert "formulations" not in {unit for _, unit in _imports(path)}, path
