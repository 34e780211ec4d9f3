"""Shared fixtures: the bundled profile, the paper instances, and instance documents."""

from __future__ import annotations

import copy
import json
import os
import stat
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from skyhaul_opt.capacity import load_bundled_profile
from skyhaul_opt.instance import read_instance

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "instances" / "paper"
PAPER_NAMES = ("exp1-near", "exp1-far", "exp2", "exp3-before", "exp3-after")
SKYHAUL_COMMAND = (sys.executable, "-m", "skyhaul_opt")


@pytest.fixture(scope="session")
def skyhaul() -> Callable[..., subprocess.CompletedProcess[str]]:
    """``run(*args, cwd=None, timeout=300, input=None)``: ``skyhaul ARGS`` in a new process.

    It runs ``python -m skyhaul_opt`` with the running interpreter, so it needs no console
    script on PATH and never skips (``tests/cli/test_commands.py`` checks the script itself).
    Without ``input`` the command's stdin is ``/dev/null``, so a read of stdin cannot hang.
    """

    def run(
        *args: object, cwd: Path | None = None, timeout: float = 300, input: str | None = None
    ) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [*SKYHAUL_COMMAND, *map(str, args)],
            capture_output=True,
            text=True,
            cwd=cwd,
            timeout=timeout,
            input=input,
            stdin=subprocess.DEVNULL if input is None else None,
            check=False,
        )

    return run


@pytest.fixture(scope="session")
def profile():
    """The bundled wap60g-paper profile."""
    return load_bundled_profile("wap60g-paper")


@pytest.fixture(scope="session")
def paper_instances():
    """The paper's field experiments, by name."""
    return {name: read_instance(PAPER / f"{name}.json") for name in PAPER_NAMES}


@pytest.fixture
def base_document():
    """A fresh, valid instance document (exp1-near) to modify in a test."""
    return copy.deepcopy(json.loads((PAPER / "exp1-near.json").read_text()))


@pytest.fixture
def null_device() -> Callable[[Path], Path]:
    """``make(path)``: a private character device like /dev/null (major 1, minor 3) at ``path``.

    Tests of output targets use these nodes, never the machine's own ``/dev``.
    """

    def make(path: Path) -> Path:
        try:
            os.mknod(path, stat.S_IFCHR | 0o600, os.makedev(1, 3))
        except PermissionError:
            pytest.skip("creating a device node needs CAP_MKNOD (run as root)")
        return path

    return make
