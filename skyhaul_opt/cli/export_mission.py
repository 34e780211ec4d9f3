"""``skyhaul export-mission``: one mission file per vehicle of a migration plan."""

from __future__ import annotations

import argparse
import datetime as dt
import math
import sys
from typing import TYPE_CHECKING

from skyhaul_opt import limits
from skyhaul_opt.cli.arguments import MAX_LENGTH_M, real
from skyhaul_opt.cli.registry import COMMANDS
from skyhaul_opt.errors import InputError
from skyhaul_opt.instance import read_instance
from skyhaul_opt.migration import read_plan
from skyhaul_opt.missions import Home, MissionOptions, export_missions, parse_utc, write_export
from skyhaul_opt.missions.autopilot import read_vehicle_params
from skyhaul_opt.missions.export import MIN_FENCE_MARGIN_M
from skyhaul_opt.missions.options import DEFAULT_MAX_START_SKEW_S, MIN_MARGIN_S
from skyhaul_opt.missions.utc_time import MIN_LEAD_S, check_lead
from skyhaul_opt.missions.write import check_export_folder

if TYPE_CHECKING:
    from skyhaul_opt.missions.options import Sync

MAX_MARGIN_S = 3600.0  # an hour of slack per phase is already far more than any autopilot needs


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``export-mission`` subcommand."""
    parser = commands.add_parser(
        "export-mission",
        help=COMMANDS["export-mission"],
        description="Convert a checked migration plan (skyhaul migrate) into mission files that"
        " QGroundControl, Mission Planner, ArduPilot and PX4 accept, one per vehicle, with a"
        " manifest (missions.json) that says how the vehicles are synchronized.",
    )
    parser.add_argument("instance", help="instance file (needs the GS's geodetic origin)")
    parser.add_argument("plan", help="plan file written by skyhaul migrate")
    parser.add_argument("--format", choices=("plan", "wpl"), default="plan", dest="file_format")
    parser.add_argument("--firmware", choices=("ardupilot", "px4"), default="ardupilot")
    parser.add_argument("--out", required=True, help="directory to write (created if missing)")
    parser.add_argument(
        "--sync",
        choices=("hold", "utc"),
        default="hold",
        help="phase barriers: computed hold times (default) or NAV_DELAY to UTC times"
        " (ArduPilot only, with --start-utc; see the manifest's checklist)",
    )
    parser.add_argument(
        "--start-utc",
        help="UTC start of the migration with --sync utc, e.g. 2026-12-14T10:00:00Z, at least"
        f" {MIN_LEAD_S:g} s from now",
    )
    parser.add_argument(
        "--margin",
        type=real(MIN_MARGIN_S, MAX_MARGIN_S),
        metavar="S",
        help=f"slack added to every phase (s, {MIN_MARGIN_S:g} to {MAX_MARGIN_S:g}; default:"
        " the least that covers --max-start-skew and the vehicles' speeds)",
    )
    parser.add_argument(
        "--vehicle-params",
        metavar="FILE",
        help="the vehicles' parameters (.parm, .params or JSON) to fly the files by (default:"
        " the firmware's defaults)",
    )
    parser.add_argument(
        "--max-start-skew",
        type=real(0.0, 600.0),
        default=DEFAULT_MAX_START_SKEW_S,
        metavar="S",
        help="the files must stay safe with any vehicle starting up to this late (s, default"
        f" {DEFAULT_MAX_START_SKEW_S:g})",
    )
    parser.add_argument(
        "--home",
        action="append",
        default=[],
        metavar="ID=LAT,LON,AMSL",
        help="a vehicle's home, when it is not the GS take-off point or its depot slot",
    )
    parser.add_argument(
        "--fence-margin",
        type=real(MIN_FENCE_MARGIN_M, MAX_LENGTH_M),
        default=30.0,
        metavar="M",
        help=f"geofence margin (m, at least {MIN_FENCE_MARGIN_M:g}; default 30)",
    )
    # the names export_missions and MissionOptions give these options in their errors
    library = {
        "homes": "--home",
        "margin_s": "--margin",
        "fence_margin_m": "--fence-margin",
        "model": "--vehicle-params",
        "max_start_skew_s": "--max-start-skew",
        "start_utc": "--start-utc",
        "sync": "--sync",
    }
    parser.set_defaults(run=run, library_flags=library)


def _home(text: str) -> tuple[str, Home]:
    try:
        vehicle, values = text.split("=", 1)
        lat, lon, amsl = (float(v) for v in values.split(","))
    except ValueError:
        raise InputError("<argument>", "--home", f"must be ID=LAT,LON,AMSL, got {text!r}") from None
    if not all(math.isfinite(v) for v in (lat, lon, amsl)):
        raise InputError(
            "<argument>", "--home", f"latitude, longitude and AMSL must be finite in {text!r}"
        )
    if not (-90 <= lat <= 90 and -180 <= lon <= 180):
        raise InputError("<argument>", "--home", f"latitude/longitude out of range in {text!r}")
    if not limits.MIN_AMSL_M <= amsl <= limits.MAX_AMSL_M:
        raise InputError(
            "<argument>",
            "--home",
            f"AMSL must lie in [{limits.MIN_AMSL_M:g}, {limits.MAX_AMSL_M:g}] m in {text!r}",
        )
    return vehicle, Home(lat, lon, amsl)


def run(args: argparse.Namespace) -> int:
    """Export, report and write."""
    check_export_folder(args.out)  # before any work
    instance = read_instance(args.instance)
    plan = read_plan(args.plan)
    start = parse_utc(args.start_utc) if args.start_utc else None
    sync: Sync = args.sync
    if sync == "hold" and start is not None:
        raise InputError("<argument>", "--start-utc", "is for --sync utc; hold sync has no clock")
    if sync == "utc" and start is not None:
        check_lead(start, dt.datetime.now(dt.UTC))
    model = None
    if args.vehicle_params:
        model = read_vehicle_params(args.vehicle_params, args.firmware)
    options = MissionOptions(
        firmware=args.firmware,
        sync=sync,
        start_utc=start,
        margin_s=args.margin,
        homes=dict(_home(h) for h in args.home),
        model=model,
        max_start_skew_s=args.max_start_skew,
    )
    export = export_missions(instance, plan, args.file_format, options, args.fence_margin)
    paths = write_export(export, args.out)
    for warning in export.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    if start is not None and sync == "utc":
        ahead = (start - dt.datetime.now(dt.UTC)).total_seconds()
        if not 0 <= ahead <= 86400:
            print(
                f"warning: --start-utc is {ahead / 3600:+.1f} h from now; NAV_DELAY carries only"
                " the time of day, so the vehicles wait for its next occurrence: upload within"
                " 24 h before the start",
                file=sys.stderr,
            )
    sync_info = export.manifest["sync"]
    print(f"vehicles    {len(export.missions)} ({args.firmware}, .{args.file_format})")
    print(f"sync        {sync} (margin {sync_info['margin_s']:g} s per phase)")
    print(
        f"flown at    {export.manifest['flown_at']['vehicle']}, the plan's speeds, starts"
        f" up to {args.max_start_skew:g} s late, each up to"
        f" {export.manifest['flown_at']['altitude_error_m']:g} m off its altitude:"
        " separation kept"
    )
    for barrier in sync_info["barriers"]:
        at = f" = {barrier['utc']}" if barrier["utc"] else ""
        print(f"barrier     {barrier['name']}: t + {barrier['at_s']:.0f} s{at}")
    print(f"written     {len(paths) - 1} mission files and missions.json to {args.out}")
    return 0
