"""The export's manifest, ``missions.json``: synchronization, vehicles, notes, warnings.

Notes and warnings name the parameters of the firmware the files were exported for only.
"""

from __future__ import annotations

from skyhaul_opt.instance.model import Instance
from skyhaul_opt.missions.options import PX4_ACCEPTANCE_M, MissionOptions

SYNC_DESCRIPTION = {
    "utc": "NAV_DELAY to absolute UTC times (ArduPilot): every vehicle waits for the clock at"
    " each phase's end. A vehicle that reaches a barrier after its time waits until the same"
    " time the next day: abort it and re-plan. Go through the checklist first.",
    "hold": "computed hold times: start every mission at the same moment; each waypoint's hold"
    " makes the vehicle leave when the phase's slowest vehicle is due.",
}


def firmware_notes(instance: Instance, options: MissionOptions) -> list[str]:
    """The manifest's notes for the target firmware, in its own parameter names."""
    climb = instance.flight.climb_rate
    model = options.vehicle_model
    if options.firmware == "px4":
        notes = [
            "Headings are compass degrees of the airframe's reference axis (the nose), from"
            " which the radios' mounting offsets are measured: heading = (90 - yaw_deg) mod 360;"
            " the loiter's yaw re-aims the radios at the end.",
            f"PX4 reads every DO_CHANGE_SPEED as a horizontal speed, so the files carry only"
            f" the plan's {instance.flight.horizontal_speed:g} m/s; the vertical speeds are the"
            f" vehicle's MPC_Z_V_AUTO_UP / MPC_Z_V_AUTO_DN (flown here at"
            f" {model.climb_mps:g} / {model.descent_mps:g} m/s; the plan assumes {climb:g} m/s)"
            f" and take-offs climb at MPC_TKO_SPEED ({model.takeoff_mps:g} m/s after the"
            f" {model.takeoff_ramp_s:g} s ramp MPC_TKO_RAMP_T).",
            f"Every waypoint carries an acceptance radius of {PX4_ACCEPTANCE_M:g} m (param2),"
            " so NAV_ACC_RAD does not apply to it.",
            "Failsafe return: each file's rally point (its own slot, at its own layer); with"
            " RTL_TYPE 0 (the default) PX4 returns to the closest of home and its rally point."
            " Set RTL_RETURN_ALT per vehicle to its rtl_altitude_m so that returns stay on their"
            " layers.",
        ]
    else:
        notes = [
            "Headings are compass degrees of the airframe's reference axis (the nose), from"
            " which the radios' mounting offsets are measured: heading = (90 - yaw_deg) mod 360.",
            "ArduCopter turns the nose toward the next waypoint in transit unless"
            " WP_YAW_BEHAVIOR = 0; the final CONDITION_YAW re-aims the radios either way.",
            f"The files set the plan's speeds with DO_CHANGE_SPEED (horizontal"
            f" {instance.flight.horizontal_speed:g} m/s, climb and descent {climb:g} m/s; climb"
            " and descent types need ArduCopter 4.0 or later, ArduPilot PR 9535); take-offs"
            f" climb at WPNAV_SPEED_UP ({model.takeoff_mps:g} m/s).",
            "Failsafe return: each vehicle's rally point (its own slot, at its own layer). Set"
            " RALLY_INCL_HOME = 0 so that RTL goes to it rather than home, and RTL_ALT per"
            " vehicle to its rtl_altitude_m (in cm) so that returns stay on their layers; a"
            " .waypoints file cannot carry the rally point: upload it from the manifest.",
        ]
    notes.append(
        "Frame-3 altitudes are above each vehicle's home; give --home for a vehicle whose home"
        " is not the GS take-off point (or its depot slot) so they are corrected."
    )
    return notes


UTC_CHECKLIST = [
    "Before upload, on every vehicle: a 3-D GPS fix and valid GPS time (SYSTEM_TIME"
    " time_unix_usec set). Without it ArduPilot's NAV_DELAY to a UTC time returns a zero delay"
    " and the vehicle skips every barrier.",
    "Upload and arm every vehicle before the start time; start each mission before it. A"
    " mission started after a barrier's time waits for it until the next day (ArduPilot issue"
    " 8226): the files have no barrier at the start for that reason.",
    "Watchdog: abort (RTL) a vehicle whose reported delay ('Delaying N sec') exceeds the time"
    " left to its barrier, or that is still flying a phase after the phase's barrier.",
]


def manifest(
    instance, plan, file_format, options, margin, times, missions, files, warnings
) -> dict:
    """The manifest of an export (``missions.json``)."""
    names = list(files)
    model = options.vehicle_model
    return {
        "format": "skyhaul-missions",
        "version": 2,
        "instance": instance.name,
        "firmware": options.firmware,
        "file_format": file_format,
        "origin": {
            "lat": instance.origin.lat,
            "lon": instance.origin.lon,
            "amsl": instance.origin.amsl,
        },
        "sync": {
            "method": options.sync,
            "description": SYNC_DESCRIPTION[options.sync],
            "margin_s": margin,
            "max_start_skew_s": options.max_start_skew_s,
            "start_utc": times[0].utc.isoformat().replace("+00:00", "Z") if times[0].utc else None,
            "barriers": [
                {
                    "name": b.name,
                    "at_s": b.at_s,
                    "utc": b.utc.isoformat().replace("+00:00", "Z") if b.utc else None,
                }
                for b in times
            ],
            "checklist": UTC_CHECKLIST if options.sync == "utc" else [],
        },
        "flown_at": {
            "vehicle": model.name,
            "speeds": dict(model.sources),
            "also": "the plan's speeds, and each vehicle starting up to"
            f" {options.max_start_skew_s:g} s late",
            "altitude_error_m": instance.altitude.error,
        },
        "plan_makespan_s": plan.makespan_s,
        "vehicles": [
            {
                "id": m.vehicle,
                "role": m.role,
                "file": name,
                "home": {"lat": m.home.lat, "lon": m.home.lon, "amsl": m.home.amsl},
                "items": len(m.items),
                "departures_s": [round(t, 3) for t in m.departures_s],
                "rally": None
                if m.rally is None
                else {"lat": m.rally.lat, "lon": m.rally.lon, "alt_m": m.rally.alt},
                "rtl_altitude_m": None if m.rally is None else m.rally.alt,
            }
            for m, name in zip(missions, names, strict=True)
        ],
        "notes": firmware_notes(instance, options),
        "warnings": warnings,
    }
