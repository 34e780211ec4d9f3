"""Write a checked export: every mission file, then the manifest, each atomically.

The folder is checked before any work (:func:`check_export_folder`) and again when writing;
every target is checked before anything is touched, so a refused export leaves the previous
files and manifest as they were.
"""

from __future__ import annotations

import os
from pathlib import Path

from skyhaul_opt.errors import InputError
from skyhaul_opt.fileio import dumps_json
from skyhaul_opt.missions.export import SUFFIX, Export
from skyhaul_opt.safe_output import atomic_write_text, check_output_target


def check_export_folder(directory: str | os.PathLike[str]) -> Path:
    """The export folder, refused with one line when it exists and is not a folder.

    Commands call it before any work; :func:`write_export` calls it again.
    """
    out = Path(directory)
    if out.exists() and not out.is_dir():
        raise InputError("<argument>", "out", f"{out} exists and is not a folder")
    return out


def check_export_targets(export: Export, directory: str | os.PathLike[str]) -> Path:
    """Refuse, without writing, what :func:`write_export` would refuse; return the folder.

    A folder that does not exist yet is fine (it will be created); one that exists must hold
    no mission files of another export, and every target in it must be writable.
    """
    out = check_export_folder(directory)
    if not out.exists():
        return out
    stale = sorted(
        p.name
        for suffix in SUFFIX.values()
        for p in out.glob(f"*{suffix}")
        if p.name not in export.files
    )
    if stale:
        raise InputError(
            "<argument>",
            "out",
            f"{out} holds mission files of another export ({', '.join(stale[:3])}): use an"
            " empty folder",
        )
    # every target is checked before anything is touched: a folder, FIFO or device among
    # them stops the export with the previous files (and manifest) as they were
    check_output_target(out / "missions.json", "out")
    for name in export.files:
        check_output_target(out / name, "out")
    return out


def write_export(export: Export, directory: str | os.PathLike[str]) -> list[Path]:
    """Write every mission file, then the manifest, each atomically; return the paths.

    Examples
    --------
    >>> import tempfile
    >>> import skyhaul_opt as sk
    >>> after = sk.read_instance("instances/paper/exp3-after.json")
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     sk.write_plan(sk.plan_migration(after, None, sk.solve(after).configuration),
    ...                   f"{folder}/plan.json")
    ...     export = sk.export_missions(after, sk.read_plan(f"{folder}/plan.json"), "wpl")
    ...     written = sk.write_export(export, f"{folder}/out")
    ...     names = [p.name for p in written]
    >>> names[-1], len(names)
    ('missions.json', 5)
    """
    out = check_export_targets(export, directory)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError("<argument>", "out", f"cannot create {out}: {exc.strerror}") from None
    check_export_targets(export, out)  # again: the folder may be new
    manifest = check_output_target(out / "missions.json", "out")
    if manifest is not None and manifest.exists():
        manifest.unlink()  # no manifest until every file is written (a symlink keeps its link)
    paths = []
    for name, text in export.files.items():
        atomic_write_text(out / name, text, option="out")
        paths.append(out / name)
    atomic_write_text(out / "missions.json", dumps_json(export.manifest), option="out")
    paths.append(out / "missions.json")
    return paths
