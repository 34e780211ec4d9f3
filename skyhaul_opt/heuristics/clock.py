"""A heuristic run's time limit and its progress lines.

The long loops of the heuristics (the radial step's GS yaw search, the contraction loop, the
budget bisection) ask :meth:`RunClock.expired` between steps and stop there, keeping the best
configuration they have verified; when :meth:`RunClock.due` says so (at most every
:data:`PROGRESS_EVERY_S` seconds) they pass a short line to :meth:`RunClock.report`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

from skyhaul_opt.errors import InputError

PROGRESS_EVERY_S = 2.0
STOPPED = "time limit"


class RunClock:
    """Deadline and progress reporting of one run.

    Parameters
    ----------
    time_limit
        Seconds from now; ``None`` for no limit.
    progress
        Called with a short human-readable line on long runs; ``None`` for silence.
    every
        Seconds between progress lines; default :data:`PROGRESS_EVERY_S`.
    """

    def __init__(
        self,
        time_limit: float | None = None,
        progress: Callable[[str], None] | None = None,
        every: float | None = None,
    ) -> None:
        if time_limit is not None and (
            isinstance(time_limit, bool) or not math.isfinite(time_limit) or time_limit < 0
        ):
            raise InputError("<argument>", "time_limit", f"must be >= 0, got {time_limit}")
        self.start = time.perf_counter()
        self.deadline = None if time_limit is None else self.start + time_limit
        self.time_limit = time_limit
        self.progress = progress
        self.every = PROGRESS_EVERY_S if every is None else every
        self._last = self.start
        self.stopped = False

    def expired(self) -> bool:
        """Whether the time limit has passed (remembered in :attr:`stopped`)."""
        if self.deadline is not None and time.perf_counter() >= self.deadline:
            self.stopped = True
        return self.stopped

    def due(self) -> bool:
        """Whether a progress line is wanted now (then the next one is due in ``every`` s)."""
        if self.progress is None:
            return False
        now = time.perf_counter()
        if now - self._last < self.every:
            return False
        self._last = now
        return True

    def report(self, line: str) -> None:
        """Pass a progress line on (nothing without a ``progress`` callable)."""
        if self.progress is not None:
            self.progress(line)

    def elapsed(self) -> float:
        """Seconds since the run started."""
        return time.perf_counter() - self.start

    def remaining(self) -> float | None:
        """Seconds left of the time limit (0 once it has passed); ``None`` without one."""
        if self.time_limit is None:
            return None
        return max(self.time_limit - self.elapsed(), 0.0)
