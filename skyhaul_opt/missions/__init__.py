"""Mission files for ground control and autopilots: the thin execution module.

Data flow: a checked migration plan (:mod:`skyhaul_opt.migration`) -> per-vehicle items
(:mod:`.build`, in local metres converted by :mod:`skyhaul_opt.instance.geodesy`) -> QGC
``.plan`` (:mod:`.qgc_plan`) or WPL 110 text (:mod:`.wpl`) -> the strict reader
(:mod:`.strict`) -> the checked export (:mod:`.export`) -> files (:mod:`.write`). The rules
followed are those of ``MISSIONS.md``, checked against QGC, ArduPilot and PX4.
"""

from skyhaul_opt.missions.export import export_missions
from skyhaul_opt.missions.options import Home, MissionOptions
from skyhaul_opt.missions.utc_time import parse_utc
from skyhaul_opt.missions.write import write_export

__all__ = ["Home", "MissionOptions", "export_missions", "parse_utc", "write_export"]
