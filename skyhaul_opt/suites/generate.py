"""The suite registry, and writing a suite to a folder (``skyhaul generate``).

A suite folder holds one instance file per instance and ``suite.json``: the suite's name, the
seed, the command that made it and the instance files in order. Files are written atomically
and ``suite.json`` last, so a folder with a manifest is complete; a file that already holds
exactly its text is not rewritten.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from skyhaul_opt.errors import InputError
from skyhaul_opt.fileio import dumps_json, read_json
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.safe_output import atomic_write_text
from skyhaul_opt.suites.paradise import (
    SUITE_RULES,
    GsRadios,
    paradise_documents,
    parse_gs_radios,
)

SUITE_FORMAT = "skyhaul-suite"


def _small(seed: int) -> list[dict[str, Any]]:
    from skyhaul_opt.suites.small import small_documents

    return small_documents(seed)


def _small_multi(seed: int) -> list[dict[str, Any]]:
    from skyhaul_opt.suites.small_multi import small_multi_documents

    return small_multi_documents(seed)


def _medium(seed: int) -> list[dict[str, Any]]:
    from skyhaul_opt.suites.medium import medium_documents

    return medium_documents(seed)


def _paradise_multi(seed: int) -> list[dict[str, Any]]:
    from skyhaul_opt.suites.paradise_multi import paradise_multi_documents

    return paradise_multi_documents(seed)


def _paradise(rule: GsRadios) -> Callable[[int], list[dict[str, Any]]]:
    """The generator of the paradise suite with GS radio rule ``rule``."""

    def documents(seed: int) -> list[dict[str, Any]]:
        return paradise_documents(seed, rule)

    return documents


# The paradise suites differ only in the GS's radios: "paradise" (unlimited), then
# "paradise-enough", "paradise-enough1", "paradise-enough2" (finite, shared GS radios).
PARADISE_RULES: dict[str, GsRadios] = {
    rule.suite: rule for rule in (parse_gs_radios(text) for text in SUITE_RULES)
}

SUITES: dict[str, Callable[[int], list[dict[str, Any]]]] = {
    "small": _small,
    "small-multi": _small_multi,
    "medium": _medium,
    **{name: _paradise(rule) for name, rule in PARADISE_RULES.items()},
    "paradise-multi": _paradise_multi,
}


def paradise_variant(name: str, gs_radios: GsRadios | None) -> GsRadios:
    """The GS radio rule of suite ``name`` given ``--gs-radios`` (``None``: the suite's own).

    Raises
    ------
    InputError
        When a rule is given for a suite other than the paradise ones.
    """
    if name not in PARADISE_RULES:
        known = ", ".join(PARADISE_RULES)
        problem = f"applies to the paradise suites only ({known}), not {name!r}"
        raise InputError("<argument>", "gs_radios", problem)
    return PARADISE_RULES[name] if gs_radios is None else gs_radios


def generate_suite(
    name: str, seed: int = 1, gs_radios: GsRadios | None = None
) -> list[dict[str, Any]]:
    """The instance documents of a suite, each validated as an instance.

    Parameters
    ----------
    name
        A suite of :data:`SUITES`.
    seed
        The suite's seed.
    gs_radios
        A GS radio rule replacing a paradise suite's own (``None``: the suite as registered).
        The documents then belong to the suite ``gs_radios.suite``.

    Raises
    ------
    InputError
        For an unknown suite name, or a rule for a suite other than the paradise ones.
    """
    if name not in SUITES:
        known = ", ".join(SUITES)
        raise InputError("<argument>", "SUITE", f"unknown suite {name!r} (known: {known})")
    if gs_radios is None:
        documents = SUITES[name](seed)
    else:
        documents = _paradise(paradise_variant(name, gs_radios))(seed)
    for document in documents:
        instance_from_document(document, source=document["name"])
    return documents


def _write(path: Path, text: str) -> None:
    """Write ``text`` atomically, unless the file already holds exactly it (left untouched)."""
    if path.is_file() and path.read_bytes() == text.encode("utf-8"):
        return
    atomic_write_text(path, text)


def write_suite(
    name: str,
    documents: list[dict[str, Any]],
    out: str | os.PathLike[str],
    seed: int,
    arguments: str | None = None,
) -> Path:
    """Write every instance file, then ``suite.json``; return the manifest's path.

    Files that already hold exactly what would be written are left untouched (bytes and
    modification time), so regenerating a committed suite changes nothing. The manifest's
    ``command`` is ``skyhaul generate ARGUMENTS --out OUT --seed SEED``, where ``arguments``
    (default: ``name``) choose the suite, e.g. ``paradise --gs-radios 4``.
    """
    folder = Path(out)
    if folder.exists() and not folder.is_dir():
        raise InputError("<argument>", "folder", f"{folder} exists and is not a folder")
    folder.mkdir(parents=True, exist_ok=True)
    files = []
    for document in documents:
        path = folder / f"{document['name']}.json"
        _write(path, dumps_json(document))
        files.append(path.name)
    manifest = {
        "format": SUITE_FORMAT,
        "version": 1,
        "suite": name,
        "seed": seed,
        "command": f"skyhaul generate {arguments or name} --out {folder.as_posix()} --seed {seed}",
        "instances": files,
    }
    target = folder / "suite.json"
    _write(target, dumps_json(manifest))
    return target


def read_suite(folder: str | os.PathLike[str]) -> tuple[dict[str, Any], list[Path]]:
    """The manifest of a suite folder and its instance files, in order.

    Raises
    ------
    InputError
        When the folder has no valid ``suite.json`` or an instance file is missing.
    """
    root = Path(folder)
    manifest_path = root / "suite.json"
    if not manifest_path.is_file():
        raise InputError(str(root), "suite.json", "no suite manifest (run skyhaul generate)")
    manifest = read_json(manifest_path)
    if not isinstance(manifest, dict) or manifest.get("format") != SUITE_FORMAT:
        raise InputError(str(manifest_path), "format", f'must be "{SUITE_FORMAT}"')
    instances = manifest.get("instances")
    if not isinstance(instances, list) or not all(isinstance(f, str) for f in instances):
        raise InputError(str(manifest_path), "instances", "must be a list of file names")
    for k, name in enumerate(instances):
        if Path(name).name != name or name in instances[:k]:
            raise InputError(
                str(manifest_path), f"instances[{k}]", f"{name!r}: a plain, unique file name"
            )
    paths = [root / name for name in instances]
    for path in paths:
        if not path.is_file():
            raise InputError(str(manifest_path), "instances", f"missing file {path.name}")
    return manifest, paths
