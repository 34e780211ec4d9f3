"""Benchmark: what the adaptation loop costs, in seconds of computation per simulated hour.

A 20-application, 2-hour scenario (seeded): the applications are scattered 200-700 m from a
3-radio GS with 10-60 Mbps demands; every application flies to a new point 50-150 m away about
every ten minutes at 2 m/s and hovers in between. The replay runs with two-step (the default
method) twice in one run: with the paper's loop (a yaw-only repair, then a full re-plan) and
with the default loop (a chain repair between the two, and the surplus trigger). The report
gives, side by side, the computation per simulated hour and its split (monitoring: the
verifier at every tick; decisions: repairs, re-plans and migrations), the reconfigurations
made, and what the service got: relays aloft, demand delivered, sessions served in full.
Target (issue 14): under 60 s per simulated hour on this machine.

Run from the repository root::

    python benchmarks/replay_cost.py          # writes benchmarks/results/replay/cost.md
"""

from __future__ import annotations

import itertools
import math
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
from _common import provenance

from skyhaul_opt.adaptation import replay as replay_module
from skyhaul_opt.adaptation.read import read_scenario
from skyhaul_opt.instance.random_instances import random_document
from skyhaul_opt.safe_output import atomic_write_text

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "replay"
APPS, HOURS, SEED = 20, 2.0, 7
SPEED_MPS = 2.0
TARGET_S_PER_HOUR = 60.0


def scenario_document(seed: int = SEED) -> dict:
    """The seeded 20-application, 2-hour scenario."""
    rng = np.random.default_rng(seed)
    instance = random_document(
        rng, "cost-20", APPS, 700.0, gs_radios=3, relay_radios=3, demand_mbps=(10.0, 60.0)
    )
    for app in instance["applications"]:  # keep them 200-700 m out (room to move)
        r = max(200.0, math.hypot(app["x"], app["y"])) if "x" in app else max(200.0, app["r"])
        bearing = math.atan2(app["y"], app["x"]) if "x" in app else math.radians(app["theta_deg"])
        for key in ("x", "y", "r", "theta_deg"):
            app.pop(key, None)
        app.update(r=r, theta_deg=math.degrees(bearing))
    duration = HOURS * 3600.0
    tracks = {}
    for app in instance["applications"]:
        x, y = (
            app["r"] * math.cos(math.radians(app["theta_deg"])),
            app["r"] * math.sin(math.radians(app["theta_deg"])),
        )
        points = [{"t_s": 0.0, "x_m": x, "y_m": y}]
        t = float(rng.uniform(60.0, 600.0))
        while True:
            step, heading = rng.uniform(50.0, 150.0), rng.uniform(0.0, 2 * math.pi)
            nx, ny = x + step * math.cos(heading), y + step * math.sin(heading)
            if not 200.0 <= math.hypot(nx, ny) <= 750.0:
                nx, ny = x - step * math.cos(heading), y - step * math.sin(heading)
            arrive = t + step / SPEED_MPS
            if arrive > duration or not 200.0 <= math.hypot(nx, ny) <= 750.0:
                break
            points += [{"t_s": t, "x_m": x, "y_m": y}, {"t_s": arrive, "x_m": nx, "y_m": ny}]
            x, y, t = nx, ny, arrive + float(rng.uniform(300.0, 900.0))
        tracks[app["id"]] = points
    return {
        "name": "cost-20",
        "description": "20 applications, 2 hours, each moving every ~10 min (benchmark)",
        "instance": instance,
        "duration_s": duration,
        "tracks": tracks,
    }


def _timed(module, name: str, totals: dict[str, float]):
    """Wrap ``module.name`` so that its wall time adds up in ``totals[name]``; returns undo."""
    original = getattr(module, name)

    def wrapped(*args, **kwargs):
        begin = time.perf_counter()
        try:
            return original(*args, **kwargs)
        finally:
            totals[name] = totals.get(name, 0.0) + time.perf_counter() - begin

    setattr(module, name, wrapped)
    return lambda: setattr(module, name, original)


LOOPS = {  # label -> controller settings on top of the defaults
    "paper's loop (yaw repair, then a full re-plan)": {"chain_repair": False},
    "default (yaw repair, chain repair, then a full re-plan)": {},
}


def _time_average(samples, value) -> float:
    """Time-weighted mean of ``value(sample)`` over the timeline (each row holds until the next)."""
    total = weight = 0.0
    for here, after in itertools.pairwise(samples):
        span = after.t_s - here.t_s
        total += span * value(here)
        weight += span
    return total / weight if weight > 0 else 0.0


def run_loop(document: dict, controller: dict) -> dict:
    """Replay the scenario with ``controller`` settings; its cost and service figures."""
    scenario = read_scenario({**document, "controller": controller})
    totals: dict[str, float] = {}
    undo = [
        _timed(replay_module, "verify", totals),  # the monitoring at every tick
        _timed(replay_module, "decide", totals),  # repairs, re-plans and migrations
    ]
    begin = time.perf_counter()
    try:
        run = replay_module.replay(scenario, "two-step")
    finally:
        for restore in undo:
            restore()
    seconds = time.perf_counter() - begin
    hours = scenario.duration_s / 3600.0
    count = Counter(e.action for e in run.events)
    count["surplus"] = sum(
        e.action == "re-plan" and "relays aloft" in e.trigger for e in run.events
    )
    count["nothing better"] = sum(
        e.action == "keep" and e.note.startswith("two-step ") for e in run.events
    )
    count["refused"] = count["keep"] - count["nothing better"]
    demand = _time_average(run.samples, lambda s: sum(s.demand.values()))
    return {
        "per_hour": seconds / hours,
        "monitoring": totals.get("verify", 0.0) / hours,
        "decisions": totals.get("decide", 0.0) / hours,
        "ticks": len(run.samples),
        "period": scenario.controller.period_s,
        "count": count,
        "relays": _time_average(run.samples, lambda s: s.relays_aloft),
        "delivered": _time_average(run.samples, lambda s: s.aggregate) / demand,
        "served": _time_average(
            run.samples,
            lambda s: (
                sum(s.throughput[k] >= s.demand[k] * (1 - 1e-6) for k in s.demand) / len(s.demand)
            ),
        ),
    }


def main() -> int:
    """Replay the scenario with both loops, print and write the cost report."""
    document = scenario_document()
    results = {label: run_loop(document, settings) for label, settings in LOOPS.items()}
    paper, ours = results.values()
    lines = [
        "# The adaptation loop's cost (20 applications, 2 simulated hours)",
        "",
        "- command: `python benchmarks/replay_cost.py`",
        f"- {provenance()}",
        f"- scenario: {APPS} applications, 3-radio GS, 10-60 Mbps, each moving every ~10 min at"
        f" {SPEED_MPS:g} m/s (seed {SEED}); two-step for every full re-plan; monitoring every"
        f" {ours['period']:g} s ({ours['ticks']} timeline rows with the default loop)",
        "- both loops replayed in this one run, one after the other",
        "",
        "| loop | s per simulated hour | monitoring | decisions | full re-plans adopted (for"
        " a surplus) | re-plans that found nothing better | refusals | chain repairs | yaw"
        " repairs | relays aloft (mean) | demand delivered | sessions served in full |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, r in results.items():
        c = r["count"]
        lines.append(
            f"| {label} | {r['per_hour']:.1f} | {r['monitoring']:.1f} | {r['decisions']:.1f} |"
            f" {c['re-plan']} ({c['surplus']}) | {c['nothing better']} | {c['refused']} |"
            f" {c['chain repair']} | {c['yaw repair']} |"
            f" {r['relays']:.1f} | {100 * r['delivered']:.1f} % | {100 * r['served']:.1f} % |"
        )
    ratio = paper["per_hour"] / ours["per_hour"]
    verdict = "meets" if ours["per_hour"] < TARGET_S_PER_HOUR else "misses"
    lines += [
        "",
        f"Target (issue 14): under {TARGET_S_PER_HOUR:g} s of computation per simulated hour."
        f" The default loop {verdict} it ({ours['per_hour']:.1f} s, {ratio:.1f}x less than the"
        f" paper's loop at {paper['per_hour']:.1f} s).",
        "",
        "Monitoring and decisions are seconds per simulated hour too (the verifier at every"
        " tick; repairs, re-plans and migration planning). Refusals: no re-plan ran or it had"
        " no safe migration (e.g. two applications closer than the safety distance, a relay"
        " in an application's way). Demand delivered and"
        " sessions served are time averages over the timeline (a session under repair or"
        " re-association delivers nothing).",
        "",
    ]
    text = "\n".join(lines)
    print(text)
    OUT.mkdir(parents=True, exist_ok=True)
    atomic_write_text(OUT / "cost.md", text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
