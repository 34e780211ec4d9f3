"""Where a benchmark run writes: resume the results folder, or stage a fresh run beside it.

A plain run resumes the results already in ``OUT/<kind>.csv`` (the committed ones under
``benchmarks/results/<suite>/``). A ``--fresh`` run never touches them while it runs: it writes
every file into the staging folder ``OUT/<kind>.fresh/`` and, only when the run is complete
(results, timings and reports all written), moves each file over its namesake in ``OUT``, the
run record first. So an interrupted fresh run leaves the old results and reports as they were,
and running the command again without ``--fresh`` resumes the unfinished fresh run; ``--fresh``
again discards it and starts over. A move interrupted half-way is finished at the next start
(the staging folder then holds files but no run record).

Reading a results folder back without changing it (``skyhaul bench --report-only``,
``benchmarks/sim_readings.py``): :func:`read_results` reads the complete tasks of a results
CSV without repairing it, :func:`recorded_context` what the run recorded (its identity and
parameters, and the command and provenance of its report, from the run record; for records
made before they held the latter, from the report's header).
"""

from __future__ import annotations

import csv
import io
import json
import os
import re
from collections.abc import Collection, Sequence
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
        raise InputError("<argument>", "out", f"{out} exists and is not a folder")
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


def read_results(
    path: Path, fields: Sequence[str], optional: Collection[str] = ()
) -> list[dict[str, str]] | None:
    """The complete tasks' rows of a results CSV, in file order, without changing the file.

    Unlike :meth:`skyhaul_opt.benchmarking.results_file.ResultsFile.completed`, a torn last
    line or a task with fewer rows than it announces is skipped, not repaired in place.

    Parameters
    ----------
    path
        The CSV file.
    fields
        The result columns the benchmark writes (``task`` and ``task_rows`` come first).
    optional
        Columns that older results may lack (their rows then have no such key).

    Returns
    -------
    list of dict or None
        The rows; ``None`` when the file does not exist.

    Raises
    ------
    InputError
        When the header has other columns than ``fields`` (less the optional ones).
    """
    if not path.is_file():
        return None
    text = path.read_text(encoding="utf-8")
    text = text[: text.rfind("\n") + 1]  # a torn last line
    reader = csv.DictReader(io.StringIO(text))
    header = ["task", "task_rows", *fields]
    if reader.fieldnames is not None and (
        list(reader.fieldnames) != [c for c in header if c in reader.fieldnames]
        or not set(header) - set(reader.fieldnames) <= set(optional)
    ):
        raise InputError(
            str(path), "header", "the file has other columns than this benchmark writes"
        )
    groups: dict[str, list[dict[str, str]]] = {}
    for row in reader:
        groups.setdefault(row["task"], []).append(row)
    return [
        row for rows in groups.values() if len(rows) == int(rows[0]["task_rows"]) for row in rows
    ]


_COMMAND = re.compile(r"- command: `(.*)`")
_PROVENANCE = re.compile(r"- (.+); (\S+) job\(s\)")
RERENDERED = " [report re-rendered"
"""Where a re-render note starts when it is folded into a report's provenance line."""


def _report_header(path: Path) -> dict[str, str]:
    """The command, provenance and jobs a report's header records (what it has of them)."""
    found: dict[str, str] = {}
    if not path.is_file():
        return found
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("- ") and found:
            break  # the header's list ended
        command, provenance = _COMMAND.fullmatch(line), _PROVENANCE.fullmatch(line)
        if command and "command" not in found:
            found["command"] = command[1]
        elif provenance and "command" in found and "provenance" not in found:
            found["provenance"] = provenance[1].split(RERENDERED)[0]
            found["jobs"] = provenance[2]
    return found


def recorded_context(out: Path, kind: str) -> dict[str, str]:
    """What a results folder records of the run that made it.

    Parameters
    ----------
    out
        The results folder.
    kind
        ``gap`` or ``sim``.

    Returns
    -------
    dict of str
        ``suite``, ``seed``, ``instances_sha256`` and ``parameters`` from ``<kind>_run.json``,
        and ``command``, ``provenance`` and ``jobs`` from it too or, for a record written
        before it kept them, from the header of ``<kind>_report.md`` (a re-render note
        dropped); a key is missing when neither file has it.
    """
    found = _report_header(out / f"{kind}_report.md")
    record = out / f"{kind}_run.json"
    if record.is_file():
        try:
            run = json.loads(record.read_text(encoding="utf-8"))
        except ValueError:
            raise InputError(str(record), "", "not a JSON run record") from None
        if isinstance(run, dict):
            found.update({k: str(v) for k, v in run.items() if v is not None})
    return found
