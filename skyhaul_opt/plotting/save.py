"""Save a figure atomically (a half-written PNG is never left behind)."""

from __future__ import annotations

import os

from matplotlib.figure import Figure

from skyhaul_opt.fileio import atomic_write_with


def save_figure(figure: Figure, path: str | os.PathLike[str], dpi: int = 150) -> None:
    """Save ``figure`` to ``path``; the format follows the file suffix."""
    atomic_write_with(
        path, lambda temporary: figure.savefig(temporary, dpi=dpi, bbox_inches="tight")
    )
