"""Where a benchmark run writes: resume the results folder, or stage a fresh run beside it.

A plain run resumes the results already in ``OUT/<kind>.csv`` (the committed ones under
``benchmarks/results/<suite>/``). A ``--fresh`` run never touches them while it runs: it writes
every file into the staging folder ``OUT/<kind>.fresh/`` and, only when the run is complete
(results, timings and reports all written), moves each file over its namesake in ``OUT``, the
run record first. So an interrupted fresh run leaves the old results and reports as they were,
and running the command again without ``--fresh`` resumes the unfinished fresh run; ``--fresh``
again discards it and starts over. A move interrupted half-way is finished at the next start
(the staging folder then holds files but no run record).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from skyhaul_opt.errors import InputError

STAGING_SUFFIX = ".fresh"


def run_files(kind: str) -> tuple[str, ...]:
    """The files of a ``kind`` run, in the order a fresh run moves them (run record first).

    Parameters
    ----------
    kind
        ``gap`` or ``sim``.

    Returns
    -------
    tuple of str
        Run record, timings, plot, report, results.
    """
    return (
        f"{kind}_run.json",
        f"{kind}_times.csv",
        f"{kind}.png",
        f"{kind}_report.md",
        f"{kind}.csv",
    )


@dataclass(frozen=True)
class RunFolder:
    """The results folder a user sees, and the folder this run writes into.

    Attributes
    ----------
    out
        The results folder (``--out``).
    work
        Where this run writes: ``out`` itself, or the staging folder of a fresh run.
    kind
        ``gap`` or ``sim``.
    """

    out: Path
    work: Path
    kind: str

    @property
    def staged(self) -> bool:
        """Whether this run writes into a staging folder (a fresh run)."""
        return self.work != self.out

    def promote(self) -> None:
        """Move a staged run's files over the results folder's (run record first), then rmdir."""
        if self.staged:
            _move_staged(self.work, self.out, self.kind)


def staging_folder(out: Path, kind: str) -> Path:
    """``OUT/<kind>.fresh``: where a fresh run writes until it completes."""
    return out / f"{kind}{STAGING_SUFFIX}"


def _move_staged(staging: Path, out: Path, kind: str) -> None:
    for name in run_files(kind):
        if (staging / name).exists():
            os.replace(staging / name, out / name)
    try:
        staging.rmdir()
    except OSError:
        raise InputError(
            str(staging), "files", "the staging folder holds files a benchmark does not write"
        ) from None


def _discard(staging: Path, kind: str) -> None:
    for name in run_files(kind):
        (staging / name).unlink(missing_ok=True)
    try:
        staging.rmdir()
    except OSError:
        raise InputError(
            str(staging), "files", "the staging folder holds files a benchmark does not write"
        ) from None


def open_run_folder(out: Path, kind: str, fresh: bool) -> RunFolder:
    """The folder this run writes into, after finishing an interrupted move.

    Parameters
    ----------
    out
        The results folder (created if missing).
    kind
        ``gap`` or ``sim``.
    fresh
        Start a new run in the staging folder, discarding an unfinished one there.

    Returns
    -------
    RunFolder
        ``work`` is the staging folder for a fresh run and for the resume of an unfinished
        one, else ``out``.

    Raises
    ------
    InputError
        When ``out`` or the staging folder exists and is not a folder, or the staging folder
        holds files of its own.
    """
    if out.exists() and not out.is_dir():
        raise InputError("<argument>", "--out", f"{out} exists and is not a folder")
    staging = staging_folder(out, kind)
    if staging.exists() and not staging.is_dir():
        raise InputError(str(staging), "staging folder", "exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    if staging.is_dir() and not (staging / run_files(kind)[0]).exists():
        _move_staged(staging, out, kind)  # a move interrupted after the run record went
    if fresh:
        if staging.is_dir():
            _discard(staging, kind)
        staging.mkdir()
        return RunFolder(out, staging, kind)
    if staging.is_dir():
        return RunFolder(out, staging, kind)
    return RunFolder(out, out, kind)
