"""``skyhaul replay``: the adaptation loop over a scenario, one run per method."""

from __future__ import annotations

import argparse
import sys

from tqdm import tqdm

from skyhaul_opt.adaptation.mission_export import check_exportable, replay_exports
from skyhaul_opt.adaptation.outputs import ACTED, check_replay_folder, write_replay
from skyhaul_opt.adaptation.params import ControllerParams
from skyhaul_opt.adaptation.read import read_scenario
from skyhaul_opt.adaptation.replay import Replay, replay
from skyhaul_opt.cli.registry import COMMANDS
from skyhaul_opt.params import spec_of

METHOD_CHOICES = spec_of(
    next(f for f in ControllerParams.__dataclass_fields__.values() if f.name == "method")
).choices


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``replay`` subcommand."""
    parser = commands.add_parser(
        "replay",
        help=COMMANDS["replay"],
        description="Simulate SkyHaul's control loop on a scenario's clock: the applications"
        " follow their tracks, the verifier measures every session, the controller repairs"
        " yaws or re-plans and migrates. Writes timeline.csv, events.json, the configurations,"
        " the migration plans and timeline.png into --out. See docs/adaptation.md.",
    )
    parser.add_argument("scenario", help="scenario file (JSON)")
    parser.add_argument(
        "--method",
        action="append",
        choices=METHOD_CHOICES,
        help="method of the initial configuration and every re-plan; give it again to run"
        " several methods side by side (default: the scenario's controller.method)",
    )
    parser.add_argument("--out", required=True, help="folder to write (created if missing)")
    parser.add_argument(
        "--export-missions",
        action="store_true",
        help="also write each migration's mission files (QGC .plan, ArduPilot) into"
        " OUT/missions/METHOD-K/; the instance needs a geodetic origin",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(run=run)


def _run(scenario, method: str, shown: bool) -> Replay:
    bar = tqdm(
        total=scenario.duration_s,
        desc=method,
        unit="s",
        disable=not shown,
        file=sys.stderr,
        bar_format="{desc}: {n:.0f}/{total:.0f} s simulated [{elapsed}<{remaining}]",
    )
    with bar:

        def progress(t: float) -> None:
            bar.update(t - bar.n)

        return replay(scenario, method, progress)


def run(args: argparse.Namespace) -> int:
    """Read, replay with every method, write, print one line per method."""
    scenario = read_scenario(args.scenario)
    check_replay_folder(args.out)  # before any work: a refusal costs nothing
    if args.export_missions:
        check_exportable(scenario)
    methods = list(dict.fromkeys(args.method or [scenario.controller.method]))
    runs = [_run(scenario, m, not args.no_progress and sys.stderr.isatty()) for m in methods]
    exports = replay_exports(scenario, runs) if args.export_missions else {}
    written = write_replay(runs, args.out, exports)
    for run_ in runs:
        acted = [e for e in run_.events if e.action in ACTED]
        last = run_.samples[-1]
        print(
            f"{run_.method:<10} {len(acted)} reconfiguration(s); at {last.t_s:g} s:"
            f" {last.aggregate:.0f} Mbps, lambda {last.lam:.3f}, {last.relays_aloft} relay(s)"
        )
    print(f"wrote {len(written)} files to {args.out}")
    return 0
