"""Lower bounds on the number of relays, and what each one is a bound for.

- :func:`chain_lower_bound`, ``max_k ceil(r_k / max_range(T_k)) - 1``: a **rigorous lower bound
  for the continuous problem**. Every link of session ``k``'s route carries ``T_k`` for a time
  share of at most 1, so its capacity is at least ``T_k``, so it is no longer than the aligned
  range ``max_range(T_k)`` (no yaw gives more than the aligned capacity). A route from an
  application at distance ``r_k`` needs at least ``ceil(r_k / max_range(T_k))`` hops, hence one
  relay fewer; relays may be shared between sessions, so the bound is the maximum over
  sessions, not the sum.
- The grid Steiner optimum (:func:`skyhaul_opt.formulations.steiner.grid_steiner`): the fewest
  relays on the MILP's candidate sites that connect every application within its aligned range,
  capacities ignored. A lower bound for the DCR MILP **on the same grid** (every DCR solution on
  that grid is Steiner-feasible), **not** for the continuous problem: relays between grid
  points may need fewer.
- The Steiner-MST relay count (``--method steiner-mst``), which the paper calls its bound:
  **not a lower bound** for anything. It is the relay count of one feasible connectivity
  construction (an MST with relays inserted on long edges), so it bounds the connectivity-only
  problem from above; DCR can need more (capacities) or, with relays placed off the tree's
  edges, fewer.
"""

from __future__ import annotations

import math

from skyhaul_opt.instance.model import Instance


def chain_lower_bound(instance: Instance) -> int | None:
    """``max_k ceil(r_k / max_range(T_k)) - 1``: no configuration has fewer relays.

    Parameters
    ----------
    instance
        The instance.

    Returns
    -------
    int or None
        The bound; ``None`` when some session has no aligned range at all (no configuration
        serves it).
    """
    bound = 0
    for session in instance.sessions:
        reach = float(instance.profile.max_range(session.demand))
        if not math.isfinite(reach) or reach <= 0:
            return None
        radius = instance.application_index[session.app].radius
        # a relative tolerance keeps r = n * reach (exactly n hops) from rounding up
        hops = max(1, math.ceil(radius / reach - 1e-9))
        bound = max(bound, hops - 1)
    return bound
