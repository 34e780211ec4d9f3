"""Benchmark: what the adaptation loop costs, in seconds of computation per simulated hour.

A 20-application, 2-hour scenario (seeded): the applications are scattered 200-700 m from a
3-radio GS with 10-60 Mbps demands; every application flies to a new point 50-150 m away about
every ten minutes at 2 m/s and hovers in between. The replay runs with two-step (the default
method) and the default controller (5 s monitoring period). The report gives the computation
per simulated hour, its split (monitoring: the verifier at every tick; decisions: repairs,
re-plans and migrations), and the reconfigurations made. Target (issue 14): under 60 s per
simulated hour on this machine.

Run from the repository root::

    python benchmarks/replay_cost.py          # writes benchmarks/results/replay/cost.md
"""

from __future__ import annotations

import math
import sys
import time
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
    """Wrap ``module.name`` so that its wall time adds up in ``totals[name]``."""
    original = getattr(module, name)

    def wrapped(*args, **kwargs):
        begin = time.perf_counter()
        try:
            return original(*args, **kwargs)
        finally:
            totals[name] = totals.get(name, 0.0) + time.perf_counter() - begin

    setattr(module, name, wrapped)


def main() -> int:
    """Replay the scenario, print and write the cost report."""
    scenario = read_scenario(scenario_document())
    totals: dict[str, float] = {}
    _timed(replay_module, "verify", totals)  # the monitoring at every tick
    _timed(replay_module, "decide", totals)  # repairs, re-plans and migrations
    begin = time.perf_counter()
    run = replay_module.replay(scenario, "two-step")
    seconds = time.perf_counter() - begin
    hours = scenario.duration_s / 3600.0
    acted = [e for e in run.events if e.action in ("re-plan", "yaw repair")]
    kept = [e for e in run.events if e.action == "keep"]
    per_hour = seconds / hours
    verdict = "meets" if per_hour < TARGET_S_PER_HOUR else "misses"
    lines = [
        "# The adaptation loop's cost (20 applications, 2 simulated hours)",
        "",
        "- command: `python benchmarks/replay_cost.py`",
        f"- {provenance()}",
        f"- scenario: {APPS} applications, 3-radio GS, 10-60 Mbps, each moving every ~10 min at"
        f" {SPEED_MPS:g} m/s (seed {SEED}); two-step; monitoring every"
        f" {scenario.controller.period_s:g} s; {len(run.samples)} ticks",
        "",
        "| computation | s | s per simulated hour |",
        "|---|---|---|",
        f"| total | {seconds:.1f} | {per_hour:.1f} |",
        f"| monitoring (verifier every tick) | {totals.get('verify', 0):.1f} |"
        f" {totals.get('verify', 0) / hours:.1f} |",
        f"| decisions (repairs, re-plans, migrations) | {totals.get('decide', 0):.1f} |"
        f" {totals.get('decide', 0) / hours:.1f} |",
        "",
        f"Reconfigurations: {len(acted)} ({sum(e.action == 'yaw repair' for e in acted)} yaw"
        f" repairs, {sum(e.action == 're-plan' for e in acted)} re-plans); re-plans that found"
        f" nothing better: {len(kept)}. Target: under {TARGET_S_PER_HOUR:g} s per simulated"
        f" hour; this run {verdict} it ({per_hour:.1f} s).",
        "",
    ]
    text = "\n".join(lines)
    print(text)
    OUT.mkdir(parents=True, exist_ok=True)
    atomic_write_text(OUT / "cost.md", text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
