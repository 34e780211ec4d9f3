"""What a mission export is asked for: firmware, synchronization, margins, homes (MISSIONS.md)."""

from __future__ import annotations

import datetime as dt
import math
from dataclasses import dataclass, field
from typing import Literal

from skyhaul_opt.errors import InputError
from skyhaul_opt.missions.autopilot import DEFAULTS, AutopilotModel

Firmware = Literal["ardupilot", "px4"]
Sync = Literal["utc", "hold"]
MIN_MARGIN_S = 2.0
DEFAULT_MAX_START_SKEW_S = 5.0
PX4_ACCEPTANCE_M = 2.0  # written into every PX4 waypoint (NAV_ACC_RAD's 10 m cuts phases short)


@dataclass(frozen=True)
class Home:
    """A vehicle's home: where frame-3 altitudes are measured from."""

    lat: float
    lon: float
    amsl: float


@dataclass(frozen=True)
class MissionOptions:
    """How to turn a plan into missions.

    Attributes
    ----------
    firmware
        ``"ardupilot"`` (ArduCopter) or ``"px4"``.
    sync
        ``"hold"`` (default: computed hold times) or ``"utc"`` (ArduPilot ``NAV_DELAY`` to UTC
        times; needs ``start_utc``).
    start_utc
        The UTC time of the plan's t = 0 (``sync="utc"``).
    margin_s
        Slack added to every phase (s); ``None``: the smallest that covers the start skew and
        the difference between the plan's speeds and the vehicle's (see :func:`auto_margin`).
    homes
        Vehicles whose home is not the GS take-off point or their depot slot.
    model
        How the vehicles fly (:mod:`.autopilot`): ``None`` for the firmware's defaults, or
        the model of the user's parameter file.
    max_start_skew_s
        The export checks every vehicle starting up to this late against the others.
    """

    firmware: Firmware = "ardupilot"
    sync: Sync = "hold"
    start_utc: dt.datetime | None = None
    margin_s: float | None = None
    homes: dict[str, Home] = field(default_factory=dict)
    model: AutopilotModel | None = None
    max_start_skew_s: float = DEFAULT_MAX_START_SKEW_S

    @property
    def vehicle_model(self) -> AutopilotModel:
        """The model the vehicles fly by: the given one, or the firmware's defaults."""
        return self.model if self.model is not None else DEFAULTS[self.firmware]

    def check(self) -> None:
        """Refuse combinations the autopilots cannot fly."""
        if self.sync == "utc" and self.firmware == "px4":
            raise InputError(
                "<argument>", "sync", "PX4 has no absolute-time delay; use sync='hold'"
            )
        if self.sync == "utc" and self.start_utc is None:
            raise InputError("<argument>", "start_utc", "sync='utc' needs the start time")
        if self.model is not None and self.model.firmware != self.firmware:
            raise InputError(
                "<argument>",
                "model",
                f"is a {self.model.firmware} model, the export is for {self.firmware}",
            )
        if self.margin_s is not None and not (
            math.isfinite(self.margin_s) and self.margin_s >= MIN_MARGIN_S
        ):
            raise InputError(
                "<argument>",
                "margin_s",
                f"must be at least {MIN_MARGIN_S:g} s (holds are whole seconds), got"
                f" {self.margin_s:g}",
            )
        if not (math.isfinite(self.max_start_skew_s) and 0 <= self.max_start_skew_s <= 600):
            raise InputError(
                "<argument>",
                "max_start_skew_s",
                f"must lie in [0, 600] s, got {self.max_start_skew_s:g}",
            )
