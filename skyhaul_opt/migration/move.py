"""One vehicle's move in a migration (the unit every later step of the planner works on)."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Move:
    """One vehicle's move.

    Attributes
    ----------
    vehicle
        Vehicle id: the old relay id for a relay already flying, ``new-<id>`` for a launch,
        the application id, or the GS's id (``GS``, or a site's id with several GSs).
    role
        ``"relay"``, ``"application"`` or ``"gs"``.
    start, end
        ``(x, y)`` in metres.
    start_on_ground, end_on_ground
        Launch from, or return to, a depot slot.
    yaw_start, yaw_end
        Yaws (radians) before and after.
    from_id, to_id
        The node ids in the old and new configurations (``None`` at the depot).
    """

    vehicle: str
    role: str
    start: tuple[float, float]
    end: tuple[float, float]
    start_on_ground: bool = False
    end_on_ground: bool = False
    yaw_start: float = 0.0
    yaw_end: float = 0.0
    from_id: str | None = None
    to_id: str | None = None

    @property
    def length(self) -> float:
        """Horizontal distance flown (m)."""
        return math.dist(self.start, self.end)

    @property
    def moves(self) -> bool:
        """Whether the vehicle leaves its place (horizontally, or to or from the ground)."""
        return self.length > 1e-9 or self.start_on_ground or self.end_on_ground
