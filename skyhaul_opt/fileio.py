"""JSON reading shared by every reader (layer 1 of three), and JSON serialization.

Reading is the first of three layers (text -> raw dict -> typed data): :func:`read_json`
turns a file into plain Python objects, rejecting what JSON itself allows but our files must
not contain (duplicate keys) and what would make the reader itself fail or crawl: files over
:data:`MAX_FILE_BYTES`, nesting deeper than :data:`MAX_DEPTH` and integers with more than
:data:`MAX_INT_DIGITS` digits. ``NaN`` and ``Infinity`` literals (and overflowing numbers such
as ``1e400``, which read as infinities) are let through as floats on purpose, so that the
typed layer rejects them with the field path where they occur.

Writing files is :mod:`skyhaul_opt.safe_output`'s job.
"""

from __future__ import annotations

import json
import math
import os
import re
import stat
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from skyhaul_opt.errors import InputError, os_error_reason

MAX_FILE_BYTES = 64 * 1024 * 1024
"""Largest file a reader accepts (64 MiB; the largest bundled file is a few kB)."""

MAX_DEPTH = 64
"""Deepest nesting of arrays and objects a JSON reader accepts (our formats need 5)."""

MAX_INT_DIGITS = 30
"""Most digits an integer literal may have (no field needs more than 20)."""


class _DuplicateKeyError(ValueError):
    def __init__(self, key: str) -> None:
        super().__init__(key)
        self.key = key


class _TooManyDigitsError(ValueError):
    def __init__(self, literal: str) -> None:
        super().__init__(literal)
        self.literal = literal


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    result: dict[str, Any] = {}
    for key, value in pairs:
        if key in result:
            raise _DuplicateKeyError(key)
        result[key] = value
    return result


def _constant(name: str) -> float:
    return {"NaN": math.nan, "Infinity": math.inf, "-Infinity": -math.inf}[name]


def _integer(literal: str) -> int:
    if len(literal.lstrip("-")) > MAX_INT_DIGITS:
        raise _TooManyDigitsError(literal)
    return int(literal)


def _position(text: str, literal: str) -> str:
    """``" at line L column C"`` of the first number token ``literal`` in ``text``, if found."""
    pattern = r"(?:^|(?<=[\[,:\s]))" + re.escape(literal) + r"(?![0-9.eE])"
    match = re.search(pattern, text)
    if match is None:
        return ""
    line = text.count("\n", 0, match.start()) + 1
    column = match.start() - (text.rfind("\n", 0, match.start()) + 1) + 1
    return f" at line {line} column {column}"


def _deeper_than(document: Any, limit: int) -> bool:
    """Whether arrays and objects nest more than ``limit`` levels (iteratively, no recursion)."""
    stack = [(document, 1)]
    while stack:
        value, depth = stack.pop()
        children = value.values() if isinstance(value, dict) else value
        if depth > limit:
            return True
        stack.extend((child, depth + 1) for child in children if isinstance(child, dict | list))
    return False


def parse_json_text(text: str, source: str) -> Any:
    """Parse JSON text into plain Python objects, within the reader limits.

    Parameters
    ----------
    text
        The JSON document (a leading byte-order mark is ignored).
    source
        Name used in error messages (usually the file name).

    Returns
    -------
    Any
        The parsed document.

    Raises
    ------
    InputError
        On invalid JSON, an empty document, a duplicate key in an object, a text longer than
        :data:`MAX_FILE_BYTES` characters, nesting deeper than :data:`MAX_DEPTH` or an integer
        with more than :data:`MAX_INT_DIGITS` digits.
    """
    text = text.removeprefix("\ufeff")
    if len(text) > MAX_FILE_BYTES:
        raise InputError(source, "", f"longer than the limit of {_size(MAX_FILE_BYTES)}")
    if not text.strip():
        raise InputError(source, "", "the file is empty, expected a JSON object")
    too_deep = f"nested more than {MAX_DEPTH} levels deep"
    try:
        document = json.loads(
            text,
            object_pairs_hook=_no_duplicates,
            parse_constant=_constant,
            parse_int=_integer,
        )
    except _DuplicateKeyError as exc:
        raise InputError(source, "", f'duplicate key "{exc.key}" in a JSON object') from None
    except _TooManyDigitsError as exc:
        digits = len(exc.literal.lstrip("-"))
        where = _position(text, exc.literal)
        problem = f"an integer with {digits} digits{where} (at most {MAX_INT_DIGITS})"
        raise InputError(source, "", problem) from None
    except json.JSONDecodeError as exc:
        problem = f"invalid JSON at line {exc.lineno} column {exc.colno}: {exc.msg}"
        raise InputError(source, "", problem) from None
    except RecursionError:
        raise InputError(source, "", too_deep) from None
    if isinstance(document, dict | list) and _deeper_than(document, MAX_DEPTH):
        raise InputError(source, "", too_deep)
    return document


def _size(count: int) -> str:
    return f"{count / 2**20:g} MiB" if count >= 2**20 else f"{count} bytes"


def read_limited_bytes(path: str | os.PathLike[str], limit: int = MAX_FILE_BYTES) -> bytes:
    """Read a whole file of at most ``limit`` bytes.

    The size is checked with ``stat`` before reading (a huge, even sparse, file is never
    read), and at most ``limit + 1`` bytes are read from anything else (a pipe, a device).

    Parameters
    ----------
    path
        The file to read.
    limit
        Largest accepted size in bytes.

    Returns
    -------
    bytes
        The content.

    Raises
    ------
    InputError
        When the path does not exist, is a directory, cannot be read or is too large; the
        source is the file's name.
    """
    source = Path(path).name or str(path)
    too_large = f"larger than the limit of {_size(limit)}"
    try:
        status = os.stat(path)
        if stat.S_ISDIR(status.st_mode):
            raise InputError(source, "", "is a directory, not a file")
        if stat.S_ISREG(status.st_mode) and status.st_size > limit:
            raise InputError(source, "", f"{too_large} ({_size(status.st_size)})")
        with open(path, "rb") as stream:
            data = stream.read(limit + 1)
    except FileNotFoundError:
        raise InputError(source, "", "no such file") from None
    except IsADirectoryError:
        raise InputError(source, "", "is a directory, not a file") from None
    except OSError as exc:
        raise InputError(source, "", f"cannot read: {os_error_reason(exc)}") from None
    if len(data) > limit:
        raise InputError(source, "", too_large)
    return data


def decode_utf8(data: bytes, source: str) -> str:
    """Decode UTF-8 text, dropping a leading byte-order mark.

    Raises
    ------
    InputError
        Naming the line of the first byte that is not UTF-8.
    """
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise InputError(source, "", f"not UTF-8 text (line {line})") from None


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
        When the file cannot be read, is a directory, is larger than :data:`MAX_FILE_BYTES`,
        is not UTF-8, is not valid JSON or exceeds the limits of :func:`parse_json_text`.
    """
    source = Path(path).name or str(path)
    return parse_json_text(decode_utf8(read_limited_bytes(path), source), source)


def read_source(source: str | os.PathLike[str] | Mapping[str, Any]) -> tuple[Any, str, Path]:
    """What a reader that takes a path or a parsed document starts from.

    Returns
    -------
    tuple
        The document, its name for messages (the file name, or ``"<dict>"``) and the folder
        that relative references inside it are resolved against (the file's, or the working
        directory for a document already in memory).
    """
    if isinstance(source, Mapping):
        return dict(source), "<dict>", Path(".")
    path = Path(source)
    return read_json(path), path.name, path.parent


def dumps_json(document: Any) -> str:
    """Serialize a document as indented JSON, refusing NaN and infinities.

    Python's float ``repr`` is the shortest string that reads back to the same float, so
    numbers survive a round trip exactly.
    """
    return json.dumps(document, indent=2, allow_nan=False) + "\n"
