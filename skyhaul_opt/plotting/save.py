"""Save a figure safely: the image format checked up front, the file written atomically.

The format comes from an explicit ``format`` or the file's suffix, and must be one matplotlib
can write here (its canvas's supported file types, except ``pgf``, which needs a LaTeX
installation). The check runs before anything is drawn, and the format is passed to
``savefig`` explicitly: the atomic write's temporary file does not end with the target's
suffix.
"""

from __future__ import annotations

import os
from pathlib import Path

from matplotlib.figure import Figure

from skyhaul_opt.errors import InputError
from skyhaul_opt.safe_output import STDOUT, atomic_write_with, check_output_target

# Formats matplotlib lists but cannot write without outside tools.
_UNAVAILABLE = {"pgf": "needs a LaTeX installation"}


def image_formats() -> list[str]:
    """The image formats (file suffixes without the dot) a figure can be saved as."""
    supported = Figure().canvas.get_supported_filetypes()
    return sorted(name for name in supported if name not in _UNAVAILABLE)


def image_format(path: str | os.PathLike[str], option: str = "", format: str | None = None) -> str:
    """The format an image at ``path`` will be written in.

    Parameters
    ----------
    path
        The output file (``"-"``: standard output, which needs ``format``).
    option
        The option that named it, for messages.
    format
        An explicit format; ``None``: the file's suffix.

    Returns
    -------
    str
        The format, lower case, e.g. ``"png"``.

    Raises
    ------
    InputError
        When there is no format (no suffix, or standard output without ``format``) or
        matplotlib cannot write it; the message lists the formats it can write.
    """
    label = f"{option} {os.fspath(path)}" if option else os.fspath(path)
    known = image_formats()
    listing = ", ".join(known)
    if format is None:
        if os.fspath(path) == STDOUT:
            raise InputError(
                label, "", "standard output needs an explicit image format (e.g. format='png')"
            )
        suffix = Path(path).suffix
        if not suffix:
            problem = f"has no file extension to name the image format (one of {listing})"
            raise InputError(label, "", problem)
        format = suffix[1:]
    chosen = format.lower()
    if chosen in _UNAVAILABLE:
        raise InputError(label, "", f"image format {chosen!r} {_UNAVAILABLE[chosen]}")
    if chosen not in known:
        raise InputError(label, "", f"unknown image format {chosen!r} (known: {listing})")
    return chosen


def check_image_target(
    path: str | os.PathLike[str],
    option: str = "",
    format: str | None = None,
    *,
    allow_stdout: bool = False,
) -> str:
    """Check an image output before drawing: its format and the target (see ``safe_output``).

    Returns
    -------
    str
        The format, as :func:`image_format`.

    Raises
    ------
    InputError
        One line naming the option, as :func:`image_format` and
        :func:`skyhaul_opt.safe_output.check_output_target`.
    """
    check_output_target(path, option, allow_stdout=allow_stdout)
    return image_format(path, option, format)


def save_figure(
    figure: Figure,
    path: str | os.PathLike[str],
    dpi: int = 150,
    *,
    format: str | None = None,
    option: str = "",
    allow_stdout: bool = False,
) -> None:
    """Save ``figure`` to ``path`` atomically.

    Parameters
    ----------
    figure
        The figure.
    path
        The image file; ``"-"`` for standard output when ``allow_stdout`` (with ``format``).
    dpi
        Resolution of raster formats.
    format
        The image format; ``None``: the file suffix.
    option
        The option that named ``path``, for messages.
    allow_stdout
        Whether ``"-"`` means standard output.

    Raises
    ------
    InputError
        When the format or the target is refused (nothing is written).
    """
    chosen = check_image_target(path, option, format, allow_stdout=allow_stdout)
    atomic_write_with(
        path,
        lambda temporary: render_figure(figure, temporary, chosen, dpi),
        option=option,
        allow_stdout=allow_stdout,
    )


def render_figure(
    figure: Figure, path: str | os.PathLike[str], format: str, dpi: int = 150
) -> None:
    """Write ``figure`` to ``path`` in ``format`` (not atomic: for a temporary file).

    Parameters
    ----------
    figure
        The figure.
    path
        Where to write, whatever its name.
    format
        The image format, as :func:`image_format` returns it.
    dpi
        Resolution of raster formats.
    """
    figure.savefig(path, dpi=dpi, bbox_inches="tight", format=format)
