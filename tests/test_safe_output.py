"""safe_output: atomic writes on every kind of target, and the refusals.

Device nodes, FIFOs and sockets are private ones made under ``tmp_path``; the machine's own
``/dev`` is never touched.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import socket
import stat
import tempfile
import time
from pathlib import Path

import pytest

from skyhaul_opt import safe_output
from skyhaul_opt.errors import InputError
from skyhaul_opt.safe_output import (
    OutputError,
    atomic_path,
    atomic_write_text,
    atomic_write_with,
    check_output_target,
)

ROOT_USER = os.geteuid() == 0


@contextlib.contextmanager
def umask(mask: int):
    """Run the block with ``mask`` as the umask, restoring the old one."""
    previous = os.umask(mask)
    try:
        yield
    finally:
        os.umask(previous)


def listing(folder: Path) -> dict[str, tuple[int, int]]:
    """Names in ``folder`` with their file type and size (what a failed write must not change)."""
    result = {}
    for entry in sorted(os.listdir(folder)):
        status = os.lstat(folder / entry)
        size = status.st_size if stat.S_ISREG(status.st_mode) else 0
        result[entry] = (stat.S_IFMT(status.st_mode), size)
    return result


def refused(target: Path, option: str = "-o") -> OutputError:
    """Write to ``target`` expecting a refusal; check its (nearest existing) folder is unchanged."""
    folder = next(p for p in target.parents if p.exists())
    before = listing(folder)
    with pytest.raises(OutputError) as caught:
        atomic_write_text(target, "new\n", option=option)
    assert listing(folder) == before  # nothing written, no temporary file left
    message = str(caught.value)
    assert "\n" not in message and message.startswith(f"{option} {target}")
    assert isinstance(caught.value, InputError) and isinstance(caught.value, OSError)
    return caught.value


# --- targets that are written ----------------------------------------------------------------


@pytest.mark.parametrize("mask", [0o022, 0o077, 0o002])
def test_a_new_file_gets_the_mode_the_umask_gives(tmp_path, mask):
    """A new path is created with 0o666 & ~umask (the old code always made 0600)."""
    target = tmp_path / "new.json"
    with umask(mask):
        atomic_write_text(target, "{}\n")
    assert target.read_text() == "{}\n"
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~mask
    assert listing(tmp_path) == {"new.json": (stat.S_IFREG, 3)}


def test_an_existing_file_is_replaced_atomically_and_keeps_its_mode(tmp_path):
    """A regular file gets the new content through a rename (a new inode) and keeps 0o640."""
    target = tmp_path / "out.json"
    target.write_text("old content\n")
    os.chmod(target, 0o640)
    inode = target.stat().st_ino
    with umask(0o077):
        atomic_write_text(target, "new\n")
    assert target.read_text() == "new\n"
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    assert target.stat().st_ino != inode
    assert sorted(os.listdir(tmp_path)) == ["out.json"]


def test_a_symlink_is_followed_and_its_target_replaced(tmp_path):
    """-o link -> the link stays a link; the file it points to gets the content, mode kept."""
    real = tmp_path / "data" / "real.json"
    real.parent.mkdir()
    real.write_text("old\n")
    os.chmod(real, 0o604)
    link = tmp_path / "link.json"
    link.symlink_to(Path("data") / "real.json")
    assert check_output_target(link, "-o") == real.resolve()
    atomic_write_text(link, "new\n")
    assert link.is_symlink() and os.readlink(link) == os.path.join("data", "real.json")
    assert real.read_text() == "new\n"
    assert stat.S_IMODE(real.stat().st_mode) == 0o604
    assert sorted(os.listdir(real.parent)) == ["real.json"]


def test_a_chain_of_symlinks_is_followed_to_the_end(tmp_path):
    """link2 -> link1 -> real: real is written, both links stay links."""
    real = tmp_path / "real.txt"
    real.write_text("old")
    (tmp_path / "link1").symlink_to("real.txt")
    (tmp_path / "link2").symlink_to("link1")
    atomic_write_text(tmp_path / "link2", "new")
    assert real.read_text() == "new"
    assert (tmp_path / "link1").is_symlink() and (tmp_path / "link2").is_symlink()


def test_a_dangling_symlink_creates_the_file_it_points_to(tmp_path):
    """As a shell's > does: the link stays, its target is created with the umask's mode."""
    link = tmp_path / "out.json"
    link.symlink_to("made.json")
    with umask(0o022):
        atomic_write_text(link, "x\n")
    assert link.is_symlink() and (tmp_path / "made.json").read_text() == "x\n"
    assert stat.S_IMODE((tmp_path / "made.json").stat().st_mode) == 0o644


def test_the_temporary_file_does_not_carry_the_targets_suffix(tmp_path):
    """A writer sees ``.<name>.<random>.tmp`` beside the target, never ``*.png``."""
    seen = []
    atomic_write_with(tmp_path / "map.png", lambda temporary: seen.append(temporary))
    (temporary,) = seen
    assert temporary.parent == tmp_path and temporary.suffix == ".tmp"
    assert temporary.name.startswith(".map.png.")
    assert (tmp_path / "map.png").exists() and not temporary.exists()


def test_a_writer_that_needs_a_suffix_can_ask_for_one(tmp_path):
    """suffix='.mps' ends the temporary's name with it (for writers that infer the format)."""
    seen = []
    atomic_write_with(tmp_path / "m.mps", seen.append, suffix=".mps")
    assert seen[0].name.endswith(".tmp.mps") and (tmp_path / "m.mps").exists()


def test_stdout_is_written_only_where_allowed(tmp_path, capsys, monkeypatch):
    """'-' is standard output with allow_stdout; otherwise one line, and no file named '-'."""
    monkeypatch.chdir(tmp_path)
    atomic_write_text("-", "to stdout\n", allow_stdout=True)
    assert capsys.readouterr().out == "to stdout\n"
    with pytest.raises(OutputError, match=r"^--output -: standard output is not supported"):
        atomic_write_text("-", "x", option="--output")
    assert check_output_target("-", allow_stdout=True) is None
    assert os.listdir(tmp_path) == []


def test_stdout_receives_what_a_path_writer_wrote(capsysbinary):
    """atomic_write_with('-') copies the writer's bytes to standard output."""
    atomic_write_with("-", lambda path: path.write_bytes(b"\x89PNG..."), allow_stdout=True)
    assert capsysbinary.readouterr().out == b"\x89PNG..."


# --- targets that are refused ----------------------------------------------------------------


def test_a_directory_is_refused(tmp_path):
    """-o DIR -> one line 'is a directory' (the old code raised IsADirectoryError)."""
    target = tmp_path / "folder"
    target.mkdir()
    error = refused(target)
    assert str(error).endswith("is a directory, not a file")
    assert target.is_dir() and os.listdir(target) == []


def test_a_path_ending_with_a_slash_is_refused(tmp_path):
    """'new/' names a folder: no file called 'new' is created."""
    with pytest.raises(OutputError, match="names a folder"):
        atomic_write_text(f"{tmp_path}/new/", "x")
    assert os.listdir(tmp_path) == []


def test_a_character_device_is_refused_and_stays_a_device(tmp_path, null_device):
    """-o NODE (a private null device) -> one line; the node is still a character device.

    The old code renamed a regular file over it (as root, /dev/full became a JSON file).
    """
    node = null_device(tmp_path / "null")
    error = refused(node)
    assert str(error).endswith("is a character device, not a regular file")
    assert stat.S_ISCHR(os.lstat(node).st_mode)


def test_a_symlink_to_a_device_is_refused(tmp_path, null_device):
    """A link to a device is followed, and the device refused; link and node unchanged."""
    node = null_device(tmp_path / "null")
    link = tmp_path / "out.json"
    link.symlink_to("null")
    error = refused(link)
    assert "character device" in str(error)
    assert link.is_symlink() and stat.S_ISCHR(os.lstat(node).st_mode)


def test_a_fifo_is_refused_without_blocking(tmp_path):
    """-o FIFO -> one line, at once (the FIFO is never opened, so nothing waits for a reader)."""
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    started = time.monotonic()
    error = refused(fifo)
    assert time.monotonic() - started < 5
    assert "named pipe" in str(error) and stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_a_socket_is_refused(tmp_path):
    """-o SOCKET -> one line; the socket stays."""
    path = tmp_path / "sock"
    with socket.socket(socket.AF_UNIX) as server:
        try:
            server.bind(str(path))
        except OSError as exc:  # a tmp_path too long for sun_path
            pytest.skip(f"cannot bind a unix socket here: {exc}")
        assert "is a socket" in str(refused(path))
        assert stat.S_ISSOCK(os.lstat(path).st_mode)


def test_a_missing_folder_is_refused(tmp_path):
    """-o missing/out.json -> one line naming the folder; nothing created."""
    error = refused(tmp_path / "missing" / "out.json")
    assert f"folder {tmp_path / 'missing'} does not exist" in str(error)


def test_a_dangling_symlink_into_a_missing_folder_is_refused(tmp_path):
    """The link points into a folder that does not exist: one line mentioning the link."""
    link = tmp_path / "out.json"
    link.symlink_to("nowhere/made.json")
    error = refused(link)
    assert "does not exist (a symlink to" in str(error)


def test_a_symlink_loop_is_refused(tmp_path):
    """loop -> loop: one line, no traceback."""
    (tmp_path / "loop").symlink_to("loop")
    assert "symbolic links" in str(refused(tmp_path / "loop"))


def test_an_empty_path_is_refused():
    """-o '' -> one line."""
    with pytest.raises(OutputError, match=r"^--output: the output path is empty$"):
        check_output_target("", "--output")


@pytest.mark.skipif(ROOT_USER, reason="root may write into a read-only folder")
def test_a_read_only_folder_is_refused_up_front_for_a_user(tmp_path):
    """As a normal user, a 0o555 folder is refused before any work, and at write time."""
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        with pytest.raises(OutputError, match=r"cannot write in folder .*permission denied"):
            check_output_target(folder / "out.json", "-o")
        refused(folder / "out.json")
    finally:
        folder.chmod(0o755)


@pytest.mark.skipif(ROOT_USER, reason="root may write a read-only file")
def test_a_read_only_file_is_refused_for_a_user(tmp_path):
    """A 0o444 file is not replaced behind its owner's back (a rename could)."""
    target = tmp_path / "out.json"
    target.write_text("keep")
    target.chmod(0o444)
    assert "is read-only" in str(refused(target))
    assert target.read_text() == "keep"


@pytest.mark.skipif(not ROOT_USER, reason="what root sees; the user case is tested above")
def test_root_writes_into_a_read_only_folder_as_the_system_allows(tmp_path):
    """The helper does not second-guess the permissions: os.access says root may, so it does.

    This is the documented behaviour (docs/formats.md, "Output files"); the refusal a user
    gets is tested with the permission error mocked, below.
    """
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    assert os.access(folder, os.W_OK)
    atomic_write_text(folder / "out.json", "x")
    assert (folder / "out.json").read_text() == "x"


def as_nobody(action) -> str:
    """Run ``action()`` in a forked child with the uid and gid of ``nobody``; return its output.

    The child returns what ``action`` returned, or ``"OutputError: <message>"``.
    """
    reader, writer = os.pipe()
    child = os.fork()
    if child == 0:  # pragma: no cover - runs in the child
        try:
            os.setgroups([])
            os.setgid(65534)
            os.setuid(65534)
            try:
                result = str(action())
            except OutputError as exc:
                result = f"OutputError: {exc}"
            os.write(writer, result.encode())
        finally:
            os._exit(0)
    os.close(writer)
    with os.fdopen(reader, "rb") as stream:
        output = stream.read().decode()
    os.waitpid(child, 0)
    return output


@pytest.mark.skipif(not ROOT_USER, reason="needs root to drop to another user")
def test_a_read_only_folder_is_refused_for_an_unprivileged_process():
    """Root drops to nobody in a child: a 0o555 folder is refused up front and at write time.

    (tmp_path sits in a 0700 folder nobody cannot enter, so this uses a private mkdtemp.)
    """
    base = Path(tempfile.mkdtemp(prefix="skyhaul-ro-"))
    try:
        base.chmod(0o755)
        folder = base / "ro"
        folder.mkdir(mode=0o555)
        folder.chmod(0o555)
        target = folder / "out.json"
        checked = as_nobody(lambda: check_output_target(target, "-o"))
        assert checked == (
            f"OutputError: -o {target}: cannot write in folder {folder}: permission denied"
        )
        written = as_nobody(lambda: atomic_write_text(target, "x", option="-o"))
        assert written.startswith(f"OutputError: -o {target}: cannot write in folder")
        assert os.listdir(folder) == []
    finally:
        shutil.rmtree(base)


def test_a_folder_that_refuses_the_temporary_file_gives_one_line(tmp_path, monkeypatch):
    """mkstemp failing with EACCES (what a user meets in a read-only folder) -> one line."""

    def denied(*_, **__):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(safe_output.tempfile, "mkstemp", denied)
    error = refused(tmp_path / "out.json")
    assert str(error) == f"-o {tmp_path / 'out.json'}: cannot write in folder {tmp_path}:" + (
        " Permission denied"
    )


def test_an_access_check_that_says_no_refuses_up_front(tmp_path, monkeypatch):
    """check_output_target asks os.access about the folder (as a user would be refused)."""
    monkeypatch.setattr(safe_output.os, "access", lambda *_: False)
    with pytest.raises(OutputError, match=r"cannot write in folder .*: permission denied"):
        check_output_target(tmp_path / "out.json", "-o")


def test_a_failing_rename_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    """os.replace failing (EROFS, EXDEV, ...) -> one line; old content kept; no stray file."""

    def fail(*_):
        raise OSError(30, "Read-only file system")

    target = tmp_path / "out.json"
    target.write_text("previous")
    monkeypatch.setattr(safe_output.os, "replace", fail)
    with pytest.raises(OutputError, match=r"cannot write: Read-only file system$"):
        atomic_write_text(target, "new", option="-o")
    assert target.read_text() == "previous" and os.listdir(tmp_path) == ["out.json"]


def test_a_failing_writer_leaves_nothing_behind(tmp_path):
    """An exception in the writer: the target is untouched and the temporary removed."""
    target = tmp_path / "out.json"
    target.write_text("previous")

    def broken(path: Path) -> None:
        path.write_text("half")
        raise ValueError("boom")

    with pytest.raises(ValueError, match="boom"):
        atomic_write_with(target, broken)
    assert target.read_text() == "previous" and os.listdir(tmp_path) == ["out.json"]


def test_a_target_that_became_a_directory_during_the_work_is_refused(tmp_path):
    """The write re-checks: a folder made at the target while the work ran is not replaced."""
    target = tmp_path / "out.json"
    with pytest.raises(OutputError, match="is a directory"), atomic_path(target) as temporary:
        temporary.write_text("x")
        target.mkdir()
    assert target.is_dir() and os.listdir(tmp_path) == ["out.json"]


def test_nested_atomic_paths_write_both_files_or_neither(tmp_path):
    """An error after both temporaries were written commits neither file."""
    first, second = tmp_path / "a.json", tmp_path / "b.png"
    with pytest.raises(RuntimeError), atomic_path(first) as one, atomic_path(second) as two:
        one.write_text("a")
        two.write_text("b")
        raise RuntimeError("plot failed")
    assert os.listdir(tmp_path) == []
