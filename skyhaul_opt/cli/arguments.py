"""Argument types for the command line: every number finite and in range, checked at parse time.

``argparse`` calls a ``type=`` function on the option's text; raising
:class:`argparse.ArgumentTypeError` makes it print one line naming the option, e.g.
``skyhaul solve: error: argument --yaw-step: must be > 0, got 0 (see skyhaul solve --help)``,
and exit with code 2, before any file is read or any work starts. The ranges are the toolkit's
sane ranges (``docs/formats.md`` lists them beside the file fields').
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable

from skyhaul_opt import limits
from skyhaul_opt.validation import show_number, show_text

# Integers longer than this are refused before int() parses them (int() of a huge string is
# quadratic, and no option needs more digits).
_MAX_DIGITS = 18


def _bounds_text(
    minimum: float | None, maximum: float | None, above: float | None, below: float | None
) -> list[tuple[Callable[[float], bool], str]]:
    checks: list[tuple[Callable[[float], bool], str]] = []
    if minimum is not None:
        checks.append((lambda v: v >= minimum, f"must be >= {show_number(minimum)}"))
    if above is not None:
        checks.append((lambda v: v > above, f"must be > {show_number(above)}"))
    if maximum is not None:
        checks.append((lambda v: v <= maximum, f"must be <= {show_number(maximum)}"))
    if below is not None:
        checks.append((lambda v: v < below, f"must be < {show_number(below)}"))
    return checks


def real(
    minimum: float | None = None,
    maximum: float | None = None,
    *,
    above: float | None = None,
    below: float | None = None,
) -> Callable[[str], float]:
    """An argparse type for a finite float in a range.

    Parameters
    ----------
    minimum, maximum
        Inclusive bounds (``None``: none).
    above, below
        Exclusive bounds (``None``: none).

    Returns
    -------
    Callable[[str], float]
        The parser; it raises :class:`argparse.ArgumentTypeError` with the problem.
    """
    checks = _bounds_text(minimum, maximum, above, below)

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a number, got {show_text(text)!r}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be a finite number, got {show_text(text)!r}")
        for ok, problem in checks:
            if not ok(value):
                raise argparse.ArgumentTypeError(f"{problem}, got {show_text(text)}")
        return value

    parse.__name__ = "number"  # argparse names the type in its fallback message
    return parse


def integer(minimum: int | None = None, maximum: int | None = None) -> Callable[[str], int]:
    """An argparse type for an integer in an inclusive range.

    Parameters
    ----------
    minimum, maximum
        Inclusive bounds (``None``: none).

    Returns
    -------
    Callable[[str], int]
        The parser; it raises :class:`argparse.ArgumentTypeError` with the problem.
    """
    checks = _bounds_text(minimum, maximum, None, None)

    def parse(text: str) -> int:
        digits = text.strip().lstrip("+-")
        if not digits.isdigit() or len(digits) > _MAX_DIGITS:
            raise argparse.ArgumentTypeError(f"must be an integer, got {show_text(text)!r}")
        value = int(text)
        for ok, problem in checks:
            if not ok(value):
                raise argparse.ArgumentTypeError(f"{problem}, got {show_text(text)}")
        return value

    parse.__name__ = "integer"
    return parse


# The ranges shared by several commands (documented in docs/formats.md).
SEED = integer(0, 2**32 - 1)  # numpy's SeedSequence takes any non-negative int; 32 bits suffice
SECONDS = real(above=0.0, maximum=7 * 24 * 3600.0)
LAMBDA = real(0.0, 1.0)
MAX_LENGTH_M = limits.MAX_COORDINATE_M  # lengths and local coordinates, as in instance files


def point(text: str) -> tuple[float, float]:
    """An argparse type for ``X,Y`` in metres, each finite and within 100 km of the GS."""
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f'must be "X,Y" in metres, got {show_text(text)!r}'
        ) from None
    if not all(math.isfinite(v) and abs(v) <= MAX_LENGTH_M for v in (x, y)):
        raise argparse.ArgumentTypeError(
            f"X and Y must be finite and within {MAX_LENGTH_M:g} m, got {show_text(text)!r}"
        )
    return x, y


point.__name__ = "point"
