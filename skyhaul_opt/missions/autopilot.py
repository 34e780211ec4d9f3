"""How each autopilot flies a mission at its defaults (or at the user's parameters).

The export flies every file through one of these models (:mod:`.flight`): the plan's own
speeds, the firmware's defaults, or the vehicle's parameters read from a file. Each value
names its parameter and where the default was read.

ArduCopter (ArduPilot master before 4.7's metre-unit renames; ``libraries/AC_WPNav/AC_WPNav.cpp``,
``ArduCopter/mode_auto.cpp``, ``libraries/AP_Mission/AP_Mission.cpp``):

- ``WPNAV_SPEED`` 1000 cm/s horizontal, ``WPNAV_SPEED_UP`` 250 cm/s, ``WPNAV_SPEED_DN``
  150 cm/s, ``WPNAV_RADIUS`` 200 cm (a waypoint counts as reached within it; Copter ignores
  a waypoint's own radius, ``param2``);
- ``NAV_TAKEOFF`` climbs at ``WPNAV_SPEED_UP`` after the throttle slew ``TKOFF_SLEW_TIME``
  (2 s);
- ``DO_CHANGE_SPEED`` sets the horizontal speed (type 0 or 1), the climb speed (type 2) or the
  descent speed (type 3): ArduPilot PR 9535, merged 2018-10 (Copter 4.0 and later).

PX4 (``src/modules/mc_pos_control/*_params.yaml``, ``src/modules/navigator/``):

- ``MPC_XY_CRUISE`` 5 m/s, ``MPC_Z_V_AUTO_UP`` 3 m/s, ``MPC_Z_V_AUTO_DN`` 1.5 m/s;
- takeoff at ``MPC_TKO_SPEED`` 1.5 m/s, reached over the ramp ``MPC_TKO_RAMP_T`` 3 s;
- ``NAV_ACC_RAD`` 10 m unless the waypoint gives its own radius (``param2 > 0``);
- ``DO_CHANGE_SPEED`` sets the horizontal cruise speed whatever its type (``param1`` is not
  read, ``navigator_main.cpp``): a "climb speed" item would change the horizontal speed, so
  PX4 files never carry one, and the vertical speeds are the vehicle's parameters.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

from skyhaul_opt.errors import InputError
from skyhaul_opt.instance.model import Instance

Firmware = Literal["ardupilot", "px4"]
MAX_PARAMS_BYTES = 4 * 1024 * 1024  # a full parameter dump is a few hundred kB
MAX_SPEED_MPS = 100.0  # a parameter above this is a unit mistake, not a multicopter


@dataclass(frozen=True)
class AutopilotModel:
    """How one vehicle flies its mission's legs.

    Attributes
    ----------
    name
        What this model is, for messages ("ArduCopter defaults", "the plan's speeds", a file).
    firmware
        ``"ardupilot"`` or ``"px4"``.
    horizontal_mps, climb_mps, descent_mps
        Speeds in AUTO when no mission item changes them (m/s).
    takeoff_mps, takeoff_ramp_s
        ``NAV_TAKEOFF``'s climb speed and the time before it climbs at that speed (a linear
        ramp from 0 on PX4; the throttle slew on the ground on ArduCopter).
    acceptance_m
        A waypoint counts as reached this far from it (its hold starts then), unless the item
        gives its own radius and the firmware reads it.
    speed_items, vertical_speed_items
        Whether ``DO_CHANGE_SPEED`` sets the horizontal speed, and climb and descent speeds.
    item_radius
        Whether a waypoint's ``param2`` (acceptance radius) overrides ``acceptance_m``.
    sources
        Per attribute, the parameter and where its value comes from.
    """

    name: str
    firmware: Firmware
    horizontal_mps: float
    climb_mps: float
    descent_mps: float
    takeoff_mps: float
    takeoff_ramp_s: float
    acceptance_m: float
    speed_items: bool
    vertical_speed_items: bool
    item_radius: bool
    sources: Mapping[str, str] = field(default_factory=dict)

    def takeoff_seconds(self, height_m: float) -> float:
        """Time to climb ``height_m`` in ``NAV_TAKEOFF``."""
        if height_m <= 0:
            return 0.0
        if self.firmware == "px4" and self.takeoff_ramp_s > 0:
            ramp = self.takeoff_mps * self.takeoff_ramp_s / 2.0  # climbed during the ramp
            if height_m <= ramp:
                return math.sqrt(2.0 * height_m * self.takeoff_ramp_s / self.takeoff_mps)
            return self.takeoff_ramp_s + (height_m - ramp) / self.takeoff_mps
        return self.takeoff_ramp_s + height_m / self.takeoff_mps


ARDUCOPTER = AutopilotModel(
    name="ArduCopter defaults",
    firmware="ardupilot",
    horizontal_mps=10.0,
    climb_mps=2.5,
    descent_mps=1.5,
    takeoff_mps=2.5,
    takeoff_ramp_s=2.0,
    acceptance_m=2.0,
    speed_items=True,
    vertical_speed_items=True,
    item_radius=False,
    sources={
        "horizontal_mps": "WPNAV_SPEED 1000 cm/s (AC_WPNav.cpp)",
        "climb_mps": "WPNAV_SPEED_UP 250 cm/s (AC_WPNav.cpp)",
        "descent_mps": "WPNAV_SPEED_DN 150 cm/s (AC_WPNav.cpp)",
        "takeoff_mps": "WPNAV_SPEED_UP 250 cm/s (mode_auto.cpp takeoff)",
        "takeoff_ramp_s": "TKOFF_SLEW_TIME 2 s (Parameters.cpp)",
        "acceptance_m": "WPNAV_RADIUS 200 cm (AC_WPNav.cpp)",
    },
)

PX4 = AutopilotModel(
    name="PX4 defaults",
    firmware="px4",
    horizontal_mps=5.0,
    climb_mps=3.0,
    descent_mps=1.5,
    takeoff_mps=1.5,
    takeoff_ramp_s=3.0,
    acceptance_m=10.0,
    speed_items=True,
    vertical_speed_items=False,
    item_radius=True,
    sources={
        "horizontal_mps": "MPC_XY_CRUISE 5 m/s (multicopter_autonomous_params.yaml)",
        "climb_mps": "MPC_Z_V_AUTO_UP 3 m/s (multicopter_autonomous_params.yaml)",
        "descent_mps": "MPC_Z_V_AUTO_DN 1.5 m/s (multicopter_autonomous_params.yaml)",
        "takeoff_mps": "MPC_TKO_SPEED 1.5 m/s (multicopter_takeoff_land_params.yaml)",
        "takeoff_ramp_s": "MPC_TKO_RAMP_T 3 s (multicopter_takeoff_land_params.yaml)",
        "acceptance_m": "NAV_ACC_RAD 10 m (navigator_params.yaml)",
    },
)

DEFAULTS: dict[str, AutopilotModel] = {"ardupilot": ARDUCOPTER, "px4": PX4}

# parameter -> (attribute, factor to m/s or m or s)
PARAMETERS: dict[str, dict[str, tuple[str, float]]] = {
    "ardupilot": {
        "WPNAV_SPEED": ("horizontal_mps", 0.01),
        "WPNAV_SPEED_UP": ("climb_mps", 0.01),
        "WPNAV_SPEED_DN": ("descent_mps", 0.01),
        "WPNAV_RADIUS": ("acceptance_m", 0.01),
        "TKOFF_SLEW_TIME": ("takeoff_ramp_s", 1.0),
        # ArduCopter 4.7 and later: the same in SI units
        "WP_SPD": ("horizontal_mps", 1.0),
        "WP_SPD_UP": ("climb_mps", 1.0),
        "WP_SPD_DN": ("descent_mps", 1.0),
        "WP_RADIUS_M": ("acceptance_m", 1.0),
    },
    "px4": {
        "MPC_XY_CRUISE": ("horizontal_mps", 1.0),
        "MPC_Z_V_AUTO_UP": ("climb_mps", 1.0),
        "MPC_Z_V_AUTO_DN": ("descent_mps", 1.0),
        "MPC_TKO_SPEED": ("takeoff_mps", 1.0),
        "MPC_TKO_RAMP_T": ("takeoff_ramp_s", 1.0),
        "NAV_ACC_RAD": ("acceptance_m", 1.0),
    },
}


def plan_model(instance: Instance, firmware: Firmware) -> AutopilotModel:
    """The speeds the migration plan assumes (the instance's flight limits), exactly met."""
    flight = instance.flight
    return replace(
        DEFAULTS[firmware],
        name="the plan's speeds",
        horizontal_mps=flight.horizontal_speed,
        climb_mps=flight.climb_rate,
        descent_mps=flight.climb_rate,
        takeoff_mps=flight.climb_rate,
        takeoff_ramp_s=0.0,
        acceptance_m=0.0,
        sources={"*": f"the instance's flight limits ({instance.source})"},
    )


def _parameter_lines(text: str, source: str) -> dict[str, str]:
    """``NAME -> value text`` of a parameter file.

    A ``.parm`` file has ``NAME,VALUE`` or ``NAME VALUE`` rows, a QGC ``.params`` file
    ``vehicle component NAME VALUE type`` rows (tab separated); ``#`` starts a comment.
    """
    values: dict[str, str] = {}
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        fields = line.replace(",", " ").split()
        if len(fields) == 2:
            name, value = fields
        elif len(fields) == 5:
            name, value = fields[2], fields[3]
        else:
            raise InputError(
                source, f"line {number}", f"expected NAME,VALUE or a QGC .params row, got {raw!r}"
            )
        values[name.upper()] = value
    return values


def read_vehicle_params(
    path: str | os.PathLike[str], firmware: Firmware, source: str | None = None
) -> AutopilotModel:
    """The firmware's defaults with the values of a parameter file on top.

    Parameters
    ----------
    path
        A ``.parm`` (Mission Planner, MAVProxy), ``.params`` (QGroundControl) or ``.json``
        (``{"NAME": value}``) file; parameters this model does not use are ignored.
    firmware
        Which firmware's parameter names to read.
    source
        The name errors give the file (default: its name).

    Raises
    ------
    InputError
        An unreadable or malformed file, or a value that is not a positive finite number.
    """
    path = Path(path)
    source = source or path.name
    try:
        if path.stat().st_size > MAX_PARAMS_BYTES:
            raise InputError(source, "size", f"larger than {MAX_PARAMS_BYTES} bytes")
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(source, "file", f"cannot be read ({error})") from None
    if path.suffix.lower() == ".json":
        try:
            document = json.loads(text)
        except json.JSONDecodeError as error:
            raise InputError(source, "json", f"invalid JSON ({error.msg})") from None
        if not isinstance(document, dict):
            raise InputError(source, "json", "must be an object of NAME: value")
        values = {str(k).upper(): str(v) for k, v in document.items()}
    else:
        values = _parameter_lines(text, source)
    model = DEFAULTS[firmware]
    changes: dict[str, Any] = {}
    sources = dict(model.sources)
    for name, (attribute, factor) in PARAMETERS[firmware].items():
        if name not in values:
            continue
        try:
            value = float(values[name]) * factor
        except ValueError:
            raise InputError(source, name, f"must be a number, got {values[name]!r}") from None
        low = 0.0 if attribute in ("takeoff_ramp_s", "acceptance_m") else 1e-9
        if not (math.isfinite(value) and low <= value <= MAX_SPEED_MPS * 10):
            raise InputError(source, name, f"must be a positive finite value, got {values[name]}")
        changes[attribute] = value
        sources[attribute] = f"{name} {values[name]} ({source})"
        if attribute == "climb_mps" and firmware == "ardupilot":  # takeoff climbs at it too
            changes["takeoff_mps"] = value
            sources["takeoff_mps"] = sources[attribute]
    return replace(model, name=f"the parameters of {source}", sources=sources, **changes)
