"""Safe output files: every writer of the toolkit goes through one helper.

The helper is :func:`atomic_path` (and its two wrappers :func:`atomic_write_text` and
:func:`atomic_write_with`); :func:`check_output_target` applies the same rules up front, before
a command does any work. The rules (``docs/formats.md``, "Output files"):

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
import os
import stat
import sys
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path

from skyhaul_opt.errors import InputError, SkyhaulError, os_error_reason

STDOUT = "-"
"""The output name that means standard output (where a command allows it)."""

_NAME_IN_TEMPORARY = 64  # characters of the target's name kept in the temporary's name


class OutputError(InputError, OSError):
    """An output target that cannot or must not be written (one line, exit code 2).

    It is an :class:`OSError` too, so that code catching write failures still does.
    """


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
        raise OutputError(label, "", f"cannot be written: {os_error_reason(exc)}") from None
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
        raise OutputError(
            label, "", f"cannot use folder {folder}: {os_error_reason(exc)}"
        ) from None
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
        problem = f"cannot write in folder {final.parent}: {os_error_reason(exc)}"
        raise OutputError(label, "", problem) from None
    os.close(handle)
    temporary = Path(name)
    try:
        try:
            yield temporary
        except SkyhaulError:
            raise
        except OSError as exc:
            raise OutputError(label, "", f"cannot write: {os_error_reason(exc)}") from None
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
            raise OutputError(label, "", f"cannot write: {os_error_reason(exc)}") from None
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
    writer: Callable[[Path], object],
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
