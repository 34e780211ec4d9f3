"""Radio profile files: the JSON format, bundled profiles and reading/writing.

A profile file holds the model coefficients, the threshold and the cap::

    {"name": "wap60g-paper", "description": "...",
     "coefficients": {"a": -0.0056818, "b": -0.0576923, "c": -0.0786713,
                      "d": 0, "e": 0, "f": 1009.0909},
     "threshold_mbps": 100, "cap_mbps": 1000}

``skyhaul capacity fit`` writes the same format, with an extra ``fit`` object that records
the fit's statistics. Bundled profiles are such files in ``instances/radios/`` and are
referred to by name.
"""

from __future__ import annotations

import math
import os
from importlib import resources
from pathlib import Path
from typing import Any

import pydantic

from skyhaul_opt.capacity.profile import RadioProfile
from skyhaul_opt.errors import InputError
from skyhaul_opt.fileio import dumps_json, read_json
from skyhaul_opt.safe_output import atomic_write_text
from skyhaul_opt.validation import show_value, validate

_STRICT = pydantic.ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


class Coefficients(pydantic.BaseModel):
    """Coefficients ``a..f`` of the capacity surface (metres, degrees, Mbps)."""

    model_config = _STRICT
    a: float = pydantic.Field(description="D^2 coefficient (Mbps/m^2)")
    b: float = pydantic.Field(description="alpha^2 coefficient (Mbps/deg^2), per end")
    c: float = pydantic.Field(description="|alpha| D coefficient (Mbps/(deg m)), per end")
    d: float = pydantic.Field(description="D coefficient (Mbps/m)")
    e: float = pydantic.Field(description="|alpha| coefficient (Mbps/deg), per end")
    f: float = pydantic.Field(description="constant (Mbps)")


class ProfileSpec(pydantic.BaseModel):
    """Inline radio profile: coefficients with threshold and cap."""

    model_config = _STRICT
    name: str = pydantic.Field(default="inline", min_length=1)
    description: str = ""
    coefficients: Coefficients
    threshold_mbps: float = pydantic.Field(default=100.0, gt=0)
    cap_mbps: float = pydantic.Field(default=1000.0, gt=0)


class ProfileFile(ProfileSpec):
    """A profile file; ``fit`` holds the statistics written by ``skyhaul capacity fit``."""

    fit: dict[str, Any] | None = None

    @pydantic.field_validator("fit")
    @classmethod
    def _finite_numbers(cls, value: dict[str, Any] | None) -> dict[str, Any] | None:
        stack: list[tuple[str, Any]] = list((value or {}).items())
        while stack:
            key, item = stack.pop()
            if isinstance(item, float) and not math.isfinite(item):
                raise ValueError(f"{key} must be a finite number, got {show_value(item)}")
            if isinstance(item, dict):
                stack.extend((f"{key}.{k}", v) for k, v in item.items())
            elif isinstance(item, list):
                stack.extend((f"{key}[{i}]", v) for i, v in enumerate(item))
        return value


def profile_from_spec(spec: ProfileSpec, source: str, path: str) -> RadioProfile:
    """Build a :class:`RadioProfile` from a validated spec and check that it is usable.

    Raises
    ------
    InputError
        When the coefficients cannot describe a radio (see :meth:`RadioProfile.problems`).
    """
    k = spec.coefficients
    profile = RadioProfile(
        name=spec.name,
        a=k.a,
        b=k.b,
        c=k.c,
        d=k.d,
        e=k.e,
        f=k.f,
        threshold=spec.threshold_mbps,
        cap=spec.cap_mbps,
        description=spec.description,
    )
    problems = profile.problems()
    if problems:
        key, problem = problems[0]
        raise InputError(source, f"{path}.{key}" if path else key, problem)
    return profile


def read_profile(path: str | os.PathLike[str]) -> RadioProfile:
    """Read a profile file.

    Raises
    ------
    InputError
        When the file is missing, a directory, too large, malformed, or describes no usable
        radio (see :meth:`RadioProfile.problems` for the sane ranges).
    """
    source = Path(path).name
    spec = validate(ProfileFile, read_json(path), source)
    return profile_from_spec(spec, source, "")


def profile_document(profile: RadioProfile, fit: dict[str, Any] | None = None) -> dict:
    """The JSON document of a profile file."""
    document: dict[str, Any] = {
        "name": profile.name,
        "description": profile.description,
        "coefficients": {k: getattr(profile, k) for k in "abcdef"},
        "threshold_mbps": profile.threshold,
        "cap_mbps": profile.cap,
    }
    if fit is not None:
        document["fit"] = fit
    return document


def profile_text(profile: RadioProfile, fit: dict[str, Any] | None = None) -> str:
    """The text of a profile file (indented JSON)."""
    return dumps_json(profile_document(profile, fit))


def write_profile(
    profile: RadioProfile,
    path: str | os.PathLike[str],
    fit: dict[str, Any] | None = None,
    *,
    option: str = "",
    allow_stdout: bool = False,
) -> None:
    """Write a profile file atomically.

    ``fit`` is the fit record to keep beside the coefficients (``None``: none).
    ``path``, ``option`` (the command-line option that named it, for messages) and
    ``allow_stdout`` (whether ``"-"`` means standard output) are those of
    :func:`skyhaul_opt.safe_output.atomic_write_text`.
    """
    text = profile_text(profile, fit)
    atomic_write_text(path, text, option=option, allow_stdout=allow_stdout)


def bundled_profile_dirs() -> list[Path]:
    """Where bundled profiles are looked up, in order.

    An installed wheel carries them inside the package; a source checkout (and an editable
    install) reads them from the repository's ``instances/radios``.
    """
    dirs = []
    packaged = Path(str(resources.files("skyhaul_opt.capacity"))) / "bundled_profiles"
    if packaged.is_dir():
        dirs.append(packaged)
    checkout = Path(__file__).resolve().parents[2] / "instances" / "radios"
    if checkout.is_dir():
        dirs.append(checkout)
    return dirs


def bundled_profile_names() -> list[str]:
    """Names of the bundled profiles."""
    names = {p.stem for d in bundled_profile_dirs() for p in d.glob("*.json")}
    return sorted(names)


def load_bundled_profile(name: str, source: str = "<argument>", path: str = "") -> RadioProfile:
    """Load a bundled profile by name.

    Raises
    ------
    InputError
        When no bundled profile has that name; the message lists the known ones.
    """
    if name in bundled_profile_names():
        for directory in bundled_profile_dirs():
            candidate = directory / f"{name}.json"
            if candidate.is_file():
                return read_profile(candidate)
    known = ", ".join(bundled_profile_names()) or "none installed"
    raise InputError(source, path, f'unknown radio profile "{name}" (known: {known})')
