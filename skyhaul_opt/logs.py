"""The package's loggers: progress and solver lines go through ``logging``, never ``print``.

``skyhaul_opt.progress`` carries a searching method's line every few seconds (at ``INFO``),
``skyhaul_opt.milp`` the MILP's lines about its model. Nothing is shown unless a handler is
attached: ``skyhaul solve`` attaches one per logger (progress on standard error, the MILP's
lines on standard output) unless ``--quiet``; in a notebook,
``logging.basicConfig(level=logging.INFO)`` shows both.
"""

from __future__ import annotations

import contextlib
import logging
import sys
from collections.abc import Iterator
from typing import TextIO

LOGGER = logging.getLogger("skyhaul_opt")
PROGRESS = LOGGER.getChild("progress")
MILP = LOGGER.getChild("milp")


class _FlushingHandler(logging.StreamHandler):
    """A stream handler that writes the bare message and flushes each line."""

    def __init__(self, stream: TextIO) -> None:
        super().__init__(stream)
        self.setFormatter(logging.Formatter("%(message)s"))


@contextlib.contextmanager
def shown(routes: dict[logging.Logger, TextIO]) -> Iterator[None]:
    """Show each logger's ``INFO`` lines on its stream while the block runs (then detach).

    Parameters
    ----------
    routes
        Logger to stream, e.g. ``{PROGRESS: sys.stderr, MILP: sys.stdout}``.
    """
    attached = []
    for logger, stream in routes.items():
        handler = _FlushingHandler(stream if stream is not None else sys.stderr)
        logger.addHandler(handler)
        attached.append((logger, handler, logger.level, logger.propagate))
        logger.setLevel(logging.INFO)
        logger.propagate = False  # shown here only, not again by a root handler
    try:
        yield
    finally:
        for logger, handler, level, propagate in attached:
            logger.removeHandler(handler)
            logger.setLevel(level)
            logger.propagate = propagate
