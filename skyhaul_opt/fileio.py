"""File plumbing shared by every reader and writer: bounded JSON reading and safe atomic writes.

Reading is the first of three layers (text -> raw dict -> typed data): :func:`read_json`
turns a file into plain Python objects, rejecting what JSON itself allows but our files must
not contain (duplicate keys) and what would make the reader itself fail or crawl: files over
:data:`MAX_FILE_BYTES`, nesting deeper than :data:`MAX_DEPTH` and integers with more than
:data:`MAX_INT_DIGITS` digits. ``NaN`` and ``Infinity`` literals (and overflowing numbers such
as ``1e400``, which read as infinities) are let through as floats on purpose, so that the
typed layer rejects them with the field path where they occur.

Writing goes through one helper, :func:`atomic_path` (and its two wrappers
:func:`atomic_write_text` and :func:`atomic_write_with`); :func:`check_output_target` applies
the same rules up front, before a command does any work. The rules (``docs/formats.md``,
"Output files"):

* a new path is created atomically: a temporary file in the same folder, flushed to disk,
  then renamed to the target, with the mode the umask gives (``0o666 & ~umask``);
* an existing regular file is replaced the same way and keeps its permission bits (and, when
  the process may, its owner), like a shell's ``>``; a file the user may not write is refused;
* a symlink is followed (all the way) and its final target is written by the rules above; the
  link stays a link. A dangling symlink creates the file it points to, if that folder exists;
* a directory, device node, FIFO or socket is refused with one line, and nothing is written;
* a missing or unwritable folder is refused with one line;
* ``"-"`` means standard output, where the caller allows it (``allow_stdout=True``).

Every refusal is an :class:`OutputError`: an :class:`~skyhaul_opt.errors.InputError` (one
line, exit code 2) that is also an :class:`OSError`.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import stat
import sys
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from skyhaul_opt.errors import InputError, SkyhaulError

STDOUT = "-"
"""The output name that means standard output (where a command allows it)."""

MAX_FILE_BYTES = 64 * 1024 * 1024
"""Largest file a reader accepts (64 MiB; the largest bundled file is a few kB)."""

MAX_DEPTH = 64
"""Deepest nesting of arrays and objects a JSON reader accepts (our formats need 5)."""

MAX_INT_DIGITS = 30
"""Most digits an integer literal may have (no field needs more than 20)."""

_NAME_IN_TEMPORARY = 64  # characters of the target's name kept in the temporary's name


# ---------------------------------------------------------------------------------------------
# Reading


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
        raise InputError(source, "", f"cannot read: {_reason(exc)}") from None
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


def dumps_json(document: Any) -> str:
    """Serialize a document as indented JSON, refusing NaN and infinities.

    Python's float ``repr`` is the shortest string that reads back to the same float, so
    numbers survive a round trip exactly.
    """
    return json.dumps(document, indent=2, allow_nan=False) + "\n"


# ---------------------------------------------------------------------------------------------
# Writing


class OutputError(InputError, OSError):
    """An output target that cannot or must not be written (one line, exit code 2).

    It is an :class:`OSError` too, so that code catching write failures still does.
    """


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc) or type(exc).__name__


def _label(target: str | os.PathLike[str], option: str) -> str:
    return f"{option} {os.fspath(target)}" if option else os.fspath(target)


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "is a directory, not a file"
    if stat.S_ISCHR(mode):
        return "is a character device, not a regular file"
    if stat.S_ISBLK(mode):
        return "is a block device, not a regular file"
    if stat.S_ISFIFO(mode):
        return "is a named pipe (FIFO), not a regular file"
    if stat.S_ISSOCK(mode):
        return "is a socket, not a regular file"
    return "is not a regular file"


def current_umask() -> int:
    """The process's umask (read from ``/proc`` where possible, so it is never changed)."""
    with contextlib.suppress(OSError, ValueError):
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _existing(final: Path, label: str) -> os.stat_result | None:
    """``stat`` of the resolved target, ``None`` when it does not exist; refusals raised."""
    try:
        status = os.stat(final)
    except FileNotFoundError:
        return None
    except OSError as exc:  # a symlink loop, a path through a file, ...
        raise OutputError(label, "", f"cannot be written: {_reason(exc)}") from None
    if not stat.S_ISREG(status.st_mode):
        raise OutputError(label, "", _kind(status.st_mode))
    return status


def _resolve(target: str | os.PathLike[str], label: str) -> Path:
    text = os.fspath(target)
    if not text:
        raise OutputError(label.strip() or "<argument>", "", "the output path is empty")
    if text.endswith(os.sep):  # "out/" names a folder even when nothing exists there yet
        if os.path.isdir(text):
            raise OutputError(label, "", "is a directory, not a file")
        raise OutputError(label, "", f"names a folder (ends with {os.sep}), not a file")
    return Path(os.path.realpath(text))


def check_output_target(
    target: str | os.PathLike[str], option: str = "", *, allow_stdout: bool = False
) -> Path | None:
    """Check that ``target`` may be written, without writing anything.

    Commands call it on every output before they start work, so that a long run does not end
    with a refusal; the writers check again when they write.

    Parameters
    ----------
    target
        The output path as the user gave it; ``"-"`` for standard output.
    option
        The option that named it (e.g. ``"--output"``), used in messages; ``""``: none.
    allow_stdout
        Whether ``"-"`` (standard output) is accepted.

    Returns
    -------
    pathlib.Path or None
        The file that will be written (symlinks resolved), or ``None`` for standard output.

    Raises
    ------
    OutputError
        One line naming the option and path: a directory, device node, FIFO, socket or other
        non-regular file, a read-only file, a missing or unwritable folder, an empty path, or
        ``"-"`` where standard output is not allowed.
    """
    label = _label(target, option)
    if os.fspath(target) == STDOUT:
        if allow_stdout:
            return None
        problem = "standard output is not supported here (write ./- for a file named -)"
        raise OutputError(label, "", problem)
    final = _resolve(target, label)
    linked = f" (a symlink to {final})" if os.path.islink(target) else ""
    status = _existing(final, label)
    if status is not None and not os.access(final, os.W_OK):
        raise OutputError(label, "", f"is read-only{linked}")
    folder = final.parent
    try:
        folder_status = os.stat(folder)
    except FileNotFoundError:
        raise OutputError(label, "", f"folder {folder} does not exist{linked}") from None
    except OSError as exc:
        raise OutputError(label, "", f"cannot use folder {folder}: {_reason(exc)}") from None
    if not stat.S_ISDIR(folder_status.st_mode):
        raise OutputError(label, "", f"{folder} is not a folder{linked}")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(label, "", f"cannot write in folder {folder}: permission denied")
    return final


def _fsync_folder(folder: Path) -> None:
    with contextlib.suppress(OSError):
        descriptor = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(descriptor)
        finally:
            os.close(descriptor)


@contextlib.contextmanager
def atomic_path(
    target: str | os.PathLike[str], *, option: str = "", suffix: str = ""
) -> Iterator[Path]:
    """Yield a temporary path beside ``target``; rename it over ``target`` on success.

    The rules are those of the module docstring. The temporary file is named
    ``.<name>.<random>.tmp``: it does not end with the target's suffix, so a writer that
    infers a format from a file name must be told the format (see
    :func:`skyhaul_opt.plotting.save.save_figure`). On any exception the temporary file is
    removed and the target is left untouched; nesting two ``atomic_path`` blocks writes both
    files or neither (unless the second rename itself fails).

    Parameters
    ----------
    target
        The file to write (``"-"`` is refused: use the wrappers' ``allow_stdout``).
    option
        The option that named it, for messages.
    suffix
        Appended to the temporary's name (``.<name>.<random>.tmp<suffix>``), for a writer that
        can only infer its format from the name (HiGHS' ``writeModel``: ``".mps"``). Check
        the target's extension before the work; this does not.

    Yields
    ------
    pathlib.Path
        The temporary file to write (it exists, empty).

    Raises
    ------
    OutputError
        When the target is refused (:func:`check_output_target`), the temporary file cannot
        be created or written, or the rename fails.
    """
    label = _label(target, option)
    final = check_output_target(target, option)
    assert final is not None
    status = _existing(final, label)
    mode = stat.S_IMODE(status.st_mode) if status is not None else 0o666 & ~current_umask()
    try:
        handle, name = tempfile.mkstemp(
            prefix=f".{final.name[:_NAME_IN_TEMPORARY]}.", suffix=f".tmp{suffix}", dir=final.parent
        )
    except OSError as exc:
        problem = f"cannot write in folder {final.parent}: {_reason(exc)}"
        raise OutputError(label, "", problem) from None
    os.close(handle)
    temporary = Path(name)
    try:
        try:
            yield temporary
        except SkyhaulError:
            raise
        except OSError as exc:
            raise OutputError(label, "", f"cannot write: {_reason(exc)}") from None
        status = _existing(final, label)  # again: it may have changed during the work
        try:
            os.chmod(temporary, mode)
            if status is not None and (status.st_uid, status.st_gid) != _owner(temporary):
                with contextlib.suppress(OSError):
                    os.chown(temporary, status.st_uid, status.st_gid)
            with open(temporary, "rb+") as stream:
                os.fsync(stream.fileno())
            os.replace(temporary, final)
        except OSError as exc:
            raise OutputError(label, "", f"cannot write: {_reason(exc)}") from None
        _fsync_folder(final.parent)
    finally:
        with contextlib.suppress(OSError):
            temporary.unlink()


def _owner(path: Path) -> tuple[int, int]:
    status = os.stat(path)
    return status.st_uid, status.st_gid


def atomic_write_text(
    target: str | os.PathLike[str], text: str, *, option: str = "", allow_stdout: bool = False
) -> None:
    """Write ``text`` to ``target`` atomically (UTF-8, newline line endings).

    Parameters
    ----------
    target
        The file; ``"-"`` writes to standard output when ``allow_stdout``.
    text
        The content.
    option
        The option that named the target, for messages.
    allow_stdout
        Whether ``"-"`` means standard output (otherwise it is refused).

    Raises
    ------
    OutputError
        As :func:`atomic_path`.
    """
    if allow_stdout and os.fspath(target) == STDOUT:
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    with atomic_path(target, option=option) as temporary:
        temporary.write_text(text, encoding="utf-8", newline="\n")


def atomic_write_with(
    target: str | os.PathLike[str],
    writer: Callable[[Path], None],
    *,
    option: str = "",
    allow_stdout: bool = False,
    suffix: str = "",
) -> None:
    """Call ``writer(temporary_path)`` and move the result over ``target`` atomically.

    Parameters
    ----------
    target
        The file; ``"-"`` copies what ``writer`` wrote to standard output (binary) when
        ``allow_stdout``.
    writer
        Writes the content to the path it is given. The path does not carry the target's
        suffix.
    option
        The option that named the target, for messages.
    allow_stdout
        Whether ``"-"`` means standard output (otherwise it is refused).
    suffix
        Ending of the temporary file's name, as :func:`atomic_path`.

    Raises
    ------
    OutputError
        As :func:`atomic_path`.
    """
    if allow_stdout and os.fspath(target) == STDOUT:
        with tempfile.TemporaryDirectory(prefix="skyhaul-") as folder:
            temporary = Path(folder) / f"output{suffix}"
            writer(temporary)
            data = temporary.read_bytes()
        sys.stdout.flush()
        sys.stdout.buffer.write(data)
        sys.stdout.buffer.flush()
        return
    with atomic_path(target, option=option, suffix=suffix) as temporary:
        writer(temporary)
