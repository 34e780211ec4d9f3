"""File plumbing shared by every reader and writer: JSON text parsing and atomic writes.

Reading is the first of three layers (text -> raw dict -> typed data): :func:`read_json`
turns a file into plain Python objects, rejecting what JSON itself allows but our files must
not contain (duplicate keys). ``NaN`` and ``Infinity`` literals are let through as floats on
purpose, so that the typed layer rejects them with the field path where they occur.

Writing is atomic: the content goes to a temporary file in the target's directory, is flushed
to disk and then renamed over the target, so a reader never sees a half-written file.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from skyhaul_opt.errors import InputError


class _DuplicateKeyError(ValueError):
    def __init__(self, key: str) -> None:
        super().__init__(key)
        self.key = key


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    result: dict[str, Any] = {}
    for key, value in pairs:
        if key in result:
            raise _DuplicateKeyError(key)
        result[key] = value
    return result


def _constant(name: str) -> float:
    return {"NaN": math.nan, "Infinity": math.inf, "-Infinity": -math.inf}[name]


def parse_json_text(text: str, source: str) -> Any:
    """Parse JSON text into plain Python objects.

    Parameters
    ----------
    text
        The JSON document.
    source
        Name used in error messages (usually the file name).

    Returns
    -------
    Any
        The parsed document.

    Raises
    ------
    InputError
        On invalid JSON, an empty document or a duplicate key in an object.
    """
    if not text.strip():
        raise InputError(source, "", "the file is empty, expected a JSON object")
    try:
        return json.loads(text, object_pairs_hook=_no_duplicates, parse_constant=_constant)
    except _DuplicateKeyError as exc:
        raise InputError(source, "", f'duplicate key "{exc.key}" in a JSON object') from None
    except json.JSONDecodeError as exc:
        problem = f"invalid JSON at line {exc.lineno} column {exc.colno}: {exc.msg}"
        raise InputError(source, "", problem) from None


def read_json(path: str | os.PathLike[str]) -> Any:
    """Read a JSON file (layer 1 of every reader).

    Parameters
    ----------
    path
        The file to read.

    Returns
    -------
    Any
        The parsed document.

    Raises
    ------
    InputError
        When the file cannot be read, is not UTF-8, or is not valid JSON.
    """
    source = Path(path).name
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise InputError(source, "", "no such file") from None
    except OSError as exc:
        raise InputError(source, "", f"cannot read: {exc.strerror}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise InputError(source, "", f"not UTF-8 text (line {line})") from None
    return parse_json_text(text, source)


def dumps_json(document: Any) -> str:
    """Serialize a document as indented JSON, refusing NaN and infinities.

    Python's float ``repr`` is the shortest string that reads back to the same float, so
    numbers survive a round trip exactly.
    """
    return json.dumps(document, indent=2, allow_nan=False) + "\n"


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``target``; rename it over ``target`` on success.

    The temporary file keeps the target's suffix, so writers that infer a format from the
    name (matplotlib) still work. On any exception the temporary file is removed and the
    target is left untouched.
    """
    target = Path(target)
    directory = target.parent if str(target.parent) else Path(".")
    if not directory.is_dir():
        raise InputError(str(target), "", f"directory {directory} does not exist")
    handle, name = tempfile.mkstemp(
        prefix=f".{target.name}.", suffix=f".tmp{target.suffix}", dir=directory
    )
    os.close(handle)
    temporary = Path(name)
    try:
        yield temporary
        with open(temporary, "rb+") as stream:
            os.fsync(stream.fileno())
        os.replace(temporary, target)
    finally:
        if temporary.exists():
            temporary.unlink()


def atomic_write_text(target: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` to ``target`` atomically (UTF-8, newline line endings)."""
    with atomic_path(target) as temporary:
        temporary.write_text(text, encoding="utf-8", newline="\n")


def atomic_write_with(target: str | os.PathLike[str], writer: Callable[[Path], None]) -> None:
    """Call ``writer(temporary_path)`` and move the result over ``target`` atomically."""
    with atomic_path(target) as temporary:
        writer(temporary)
