"""The guard for what plans for one GS only (issue 16 is bringing multi-GS planning).

Multi-GS instances are read, written, verified, solved by ``two-step`` (the paper's greedy),
``two-step-assign`` and ``milp``, migrated, exported and replayed; the other methods and
``skyhaul bench sim`` still assume one GS at the origin and refuse them with one line instead of
planning for the wrong network.
"""

from __future__ import annotations

from skyhaul_opt.errors import InputError
from skyhaul_opt.instance.model import Instance


def require_single_gs(instance: Instance, what: str) -> None:
    """Refuse a multi-GS instance for something that plans for one GS at the origin.

    Parameters
    ----------
    instance
        The instance.
    what
        What refuses it, for the message (e.g. ``'method "two-step"'``).

    Raises
    ------
    InputError
        On ``ground_stations`` when the instance lists its GS sites.
    """
    if instance.multi_gs:
        raise InputError(
            instance.source,
            "ground_stations",
            f"{what} plans for one ground station at the origin; multi-GS instances"
            f" ({len(instance.sites)} sites here) are planned by two-step, two-step-assign"
            " and milp",
        )
