"""Benchmark: the paper's three field experiments replayed through the adaptation loop.

Runs the replay (two-step and MinDrone) on ``instances/scenarios/exp1.json``, ``exp2.json``
and ``exp3.json`` and sets our figures beside the paper's, two-step in the paper's loop (a
yaw-only repair, then a full re-plan) and in the default one (a chain repair between them):
the aggregate throughput before the applications move, the aggregate restored after the
reconfiguration, MinDrone's level over the same period, the relays, the reconfiguration's time
(migration plus re-association) and the computation time of each replay.

Run from the repository root::

    python benchmarks/replay_paper.py        # writes benchmarks/results/replay/report.md
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from _common import provenance

from skyhaul_opt.adaptation.outputs import write_replay
from skyhaul_opt.adaptation.read import read_scenario
from skyhaul_opt.adaptation.replay import replay
from skyhaul_opt.safe_output import atomic_write_text

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "replay"
SCENARIOS = ("exp1", "exp2", "exp3")
# what the paper reports (Mbps), section "On-demand Wireless Access"
PAPER = {
    "exp1": "before ~800 (both direct); restored ~800 with 1 relay; MinDrone <= 400, low 200",
    "exp2": "relay moves to 165 m to serve APP1 alone, GS serves APP2 directly (no figure)",
    "exp3": "relay re-purposed for APP2 via a 70 m layer; restored; MinDrone about 500",
}


def _first_move(scenario) -> float:
    return min(
        (track.waypoints[1].t_s for track in scenario.tracks.values() if len(track.waypoints) > 1),
        default=scenario.duration_s,
    )


def _mean(samples, start: float, end: float) -> float:
    chosen = [s.aggregate for s in samples if start <= s.t_s <= end]
    return sum(chosen) / len(chosen) if chosen else float("nan")


def _row(name: str, loop: str, scenario, runs, seconds) -> str:
    moved = _first_move(scenario)
    skyhaul, mindrone = runs
    end = scenario.duration_s
    acted = [e for e in skyhaul.events if e.action in ("re-plan", "chain repair", "yaw repair")]
    settled = max((e.t_s + (e.makespan_s or 0.0) for e in acted), default=moved)
    settled += scenario.controller.reassociation_s
    outage = sum((e.makespan_s or 0.0) + scenario.controller.reassociation_s for e in acted)
    relays = ", ".join(f"{e.relays_before}->{e.relays_after}" for e in acted) or "-"
    low = min((s.aggregate for s in mindrone.samples if s.t_s >= moved), default=float("nan"))
    high = max((s.aggregate for s in mindrone.samples if s.t_s > settled), default=float("nan"))
    before, restored = _mean(skyhaul.samples, 0, moved), _mean(skyhaul.samples, settled, end)
    return (
        f"| {name} | {loop} | {before:.0f} | {restored:.0f}"
        f" | {len(acted)} ({', '.join(e.action for e in acted) or '-'}) | {relays} |"
        f" {outage:.0f} | {_mean(mindrone.samples, 0, moved):.0f} | {high:.0f} / {low:.0f} |"
        f" {seconds[0]:.1f}, {seconds[1]:.1f} | {PAPER[name]} |"
    )


LOOPS = {  # label -> (controller settings on top of the scenario's, folder suffix)
    "paper's": ({"chain_repair": False}, "-paper-loop"),
    "default": ({}, ""),
}


def _timed_replay(scenario, method: str):
    begin = time.perf_counter()
    run = replay(scenario, method)
    return run, time.perf_counter() - begin


def main() -> int:
    """Replay each scenario with two-step (both loops) and MinDrone; print, write the report."""
    origin = provenance()  # before the replays' files make the tree differ from the commit
    rows = []
    for name in SCENARIOS:
        path = ROOT / "instances" / "scenarios" / f"{name}.json"
        mindrone, mindrone_s = _timed_replay(read_scenario(path), "min-drone")
        for loop, (settings, suffix) in LOOPS.items():
            document = json.loads(path.read_text())
            if isinstance(document["instance"], str):  # a path relative to the scenario file
                document["instance"] = str((path.parent / document["instance"]).resolve())
            document["controller"] = {**document.get("controller", {}), **settings}
            scenario = read_scenario(document)
            skyhaul, skyhaul_s = _timed_replay(scenario, "two-step")
            write_replay([skyhaul, mindrone], OUT / f"{name}{suffix}")
            rows.append(_row(name, loop, scenario, (skyhaul, mindrone), (skyhaul_s, mindrone_s)))
            print(rows[-1], flush=True)
    lines = [
        "# The paper's field experiments, replayed (two-step in two loops, and MinDrone)",
        "",
        "- command: `python benchmarks/replay_paper.py`",
        f"- {origin}",
        "- aggregate throughput in Mbps: *before* is the mean until the applications start"
        " moving, *restored* the mean after the last reconfiguration and its re-association;"
        " MinDrone's *after* is its highest / lowest aggregate once the applications moved",
        "- each replay's files (timeline.csv, events.json, configurations, plans,"
        " timeline.png) are in `benchmarks/results/replay/<scenario>/`",
        "",
        "- two-step runs in two loops: the paper's (a yaw-only repair, then a full re-plan) and"
        " the default (a chain repair between them; docs/adaptation.md); the paper-loop replays'"
        " files are in `<scenario>-paper-loop/`",
        "",
        "| scenario | loop | two-step before | two-step restored | reconfigurations | relays |"
        " outage s | MinDrone before | MinDrone after (high / low) | compute s (two-step,"
        " MinDrone) | paper |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
        *rows,
        "",
        'Why we differ from the paper: see docs/adaptation.md ("The paper\'s experiments").',
        "",
    ]
    text = "\n".join(lines)
    OUT.mkdir(parents=True, exist_ok=True)
    atomic_write_text(OUT / "report.md", text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
