"""Pre-solve check: sessions that no configuration can serve.

A session's traffic crosses every link of its route at full demand, and an application UAV
carries all of its sessions on its single radio. So if an application's total demand exceeds
the best capacity any link can offer (:meth:`RadioProfile.best_capacity`), no deployment,
yaw or routing serves it, and no solver needs to run to say so.
"""

from __future__ import annotations

from skyhaul_opt.errors import InfeasibleInstanceError
from skyhaul_opt.instance.model import Instance


def infeasible_sessions(instance: Instance) -> list[tuple[str, str]]:
    """Sessions that are infeasible whatever the configuration.

    Parameters
    ----------
    instance
        The instance to check.

    Returns
    -------
    list of (str, str)
        ``(session id, reason)`` pairs, in session order; empty when none is known to be
        infeasible.
    """
    best = instance.profile.best_capacity()
    found = []
    for session in instance.sessions:
        load = instance.app_load(session.app)
        if session.demand > best:
            reason = (
                f"demand {session.demand:g} Mbps exceeds the best capacity any link can offer"
                f" ({best:g} Mbps)"
            )
            found.append((session.id, reason))
        elif load > best:
            reason = (
                f"application {session.app} carries {load:g} Mbps on its single radio, more"
                f" than the best capacity any link can offer ({best:g} Mbps)"
            )
            found.append((session.id, reason))
    return found


def check_sessions_feasible(instance: Instance) -> None:
    """Raise when some session is infeasible whatever the configuration.

    Raises
    ------
    InfeasibleInstanceError
        Naming the instance file and every infeasible session.
    """
    found = infeasible_sessions(instance)
    if found:
        details = "; ".join(f"session {sid}: {reason}" for sid, reason in found)
        raise InfeasibleInstanceError(f"{instance.source}: infeasible: {details}")
