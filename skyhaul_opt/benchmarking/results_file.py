"""Results appended row by row, so that an interrupted run resumes where it stopped.

A task (one instance) writes all its rows in one append, flushed and synced, each row carrying
the task key and how many rows the task has. On resume, a torn last line (no newline) and any
task with fewer rows than it announced are dropped, and only the missing tasks are run. When
every task is done, the file is rewritten atomically in task order, so an interrupted and
resumed run ends with the same file as an uninterrupted one; a file already complete and in
order is never rewritten.
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from skyhaul_opt.errors import InputError
from skyhaul_opt.safe_output import atomic_write_text

KEY = "task"
COUNT = "task_rows"


def _render(header: Sequence[str], rows: Iterable[dict]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(header), lineterminator="\n")
    for row in rows:
        writer.writerow({k: _cell(row.get(k)) for k in header})
    return buffer.getvalue()


def _cell(value):
    if value is None:
        return ""
    if isinstance(value, bool | np.bool_):
        return "true" if value else "false"
    if isinstance(value, float | np.floating):
        return repr(float(value))
    if isinstance(value, np.integer):
        return int(value)
    return value


class ResultsFile:
    """A CSV of results grouped by task.

    Parameters
    ----------
    path
        The CSV file.
    fields
        The result columns (``task`` and ``task_rows`` are added in front).
    """

    def __init__(self, path: str | os.PathLike[str], fields: Sequence[str]) -> None:
        self.path = Path(path)
        self.header = [KEY, COUNT, *fields]

    def completed(self) -> dict[str, list[dict[str, str]]]:
        """The complete tasks already in the file (the file is repaired in place first)."""
        if not self.path.exists():
            return {}
        original = text = self.path.read_text(encoding="utf-8")
        if text and not text.endswith("\n"):
            text = text[: text.rfind("\n") + 1]  # a torn last line
        reader = csv.DictReader(io.StringIO(text))
        if reader.fieldnames is None:
            return {}
        if list(reader.fieldnames) != self.header:
            raise InputError(
                str(self.path),
                "header",
                "the file has other columns than this benchmark writes: move it away or"
                " use another out=FOLDER",
            )
        groups: dict[str, list[dict[str, str]]] = {}
        for row in reader:
            groups.setdefault(row[KEY], []).append(row)
        done = {k: rows for k, rows in groups.items() if len(rows) == int(rows[0][COUNT])}
        kept = [row for rows in done.values() for row in rows]
        repaired = ",".join(self.header) + "\n" + _render(self.header, kept)
        if repaired != original:
            atomic_write_text(self.path, repaired)  # only when a torn or short task was dropped
        return done

    def append(self, key: str, rows: list[dict]) -> None:
        """Append one task's rows in one write, flushed to disk."""
        if not self.path.exists() or self.path.stat().st_size == 0:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            atomic_write_text(self.path, ",".join(self.header) + "\n")
        tagged = [{**row, KEY: key, COUNT: len(rows)} for row in rows]
        with open(self.path, "a", encoding="utf-8", newline="") as stream:
            stream.write(_render(self.header, tagged))
            stream.flush()
            os.fsync(stream.fileno())

    def finalize(self, order: Sequence[str]) -> list[dict[str, str]]:
        """Rewrite the file in task order (atomically) unless it is so already; return its rows.

        A file already in order is left untouched (bytes and modification time), so a run that
        computed nothing does not rewrite committed results.
        """
        done = self.completed()
        rows = [row for key in order if key in done for row in done[key]]
        text = ",".join(self.header) + "\n" + _render(self.header, rows)
        if not self.path.is_file() or self.path.read_text(encoding="utf-8") != text:
            atomic_write_text(self.path, text)
        return rows
