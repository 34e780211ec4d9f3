"""The adaptation controller's parameters, with the defaults the paper leaves open.

The paper names ``Th_a`` (0.75 in its field experiments) and ``Th_e`` but gives no value for
``Th_e``, the monitoring period, a debounce or the link re-association time. The defaults here
and their reasons are in ``docs/adaptation.md``; a scenario file may set each of them.
"""

from __future__ import annotations

from dataclasses import dataclass

from skyhaul_opt.params import Params, parameter

DAY_S = 24 * 3600.0


@dataclass(frozen=True)
class ControllerParams(Params):
    """When the loop acts and how (SkyHaul's "Performance Monitoring and Adaptation")."""

    th_a: float = parameter(
        0.75,
        help="trigger (a): act when a session's satisfaction stays below this (the paper's"
        " 0.75, i.e. 330 of 450 Mbps)",
        minimum=0.0,
        maximum=1.0,
    )
    th_e: float = parameter(
        0.25,
        help="trigger (b): relieve a UAV whose battery falls below this share of a full one",
        minimum=0.0,
        maximum=1.0,
    )
    period_s: float = parameter(
        5.0,
        help="monitoring period: the loop evaluates the network this often",
        unit="s",
        above=0.0,
        maximum=DAY_S,
    )
    debounce_s: float = parameter(
        10.0,
        help="how long satisfaction must stay below th_a before the loop acts (0: at once)",
        unit="s",
        minimum=0.0,
        maximum=DAY_S,
    )
    method: str = parameter(
        "two-step",
        help="the method of a full re-plan (on a multi-GS instance: two-step, milp or"
        " two-step-assign)",
        choices=(
            "two-step",
            "air-part",
            "maxcap",
            "lns",
            "steiner-mst",
            "milp",
            "min-drone",
            "two-step-assign",
        ),
    )
    reassociation_s: float = parameter(
        3.0,
        help="time a link needs to carry traffic again after one of its ends turned or moved"
        " (the paper's throughput dip)",
        unit="s",
        minimum=0.0,
        maximum=3600.0,
    )
    repair_lambda: float = parameter(
        1.0,
        help="a yaw-only repair is adopted when the verifier gives at least this lambda;"
        " otherwise the loop re-plans in full",
        minimum=0.0,
        maximum=1.0,
    )
    chain_repair: bool = parameter(
        True,
        help="when a yaw-only repair does not suffice, first rebuild the affected"
        " applications' own chains (every other UAV stays) and re-plan in full only if that"
        " fails too (beyond the paper: its loop goes straight to a full re-plan)",
    )
    surplus: float = parameter(
        0.25,
        help="trigger (d), with chain repairs (which add relays): re-plan in full when the"
        " relays aloft exceed the last full re-plan's count by more than this share; adopted"
        " when it needs fewer relays at no lower lambda",
        minimum=0.0,
        maximum=100.0,
    )
    replan_target: float = parameter(
        1.0,
        help="the target lambda of a full re-plan (its best verified configuration is adopted"
        " when the target is not reached)",
        above=0.0,
        maximum=1.0,
    )
