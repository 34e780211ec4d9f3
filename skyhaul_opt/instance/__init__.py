"""Instances: the file format, reading in three layers, and the typed model.

``read_instance(path)`` goes text -> raw dict (:mod:`skyhaul_opt.fileio`) -> validated file
model (:mod:`.schema`) -> typed :class:`Instance` (:mod:`.build`, :mod:`.model`).
"""

from skyhaul_opt.instance.build import instance_from_document, read_instance
from skyhaul_opt.instance.document import instance_document, write_instance
from skyhaul_opt.instance.feasibility import check_sessions_feasible, infeasible_sessions
from skyhaul_opt.instance.model import (
    APP_RADIOS,
    GS_ID,
    AltitudeBand,
    Application,
    FlightParameters,
    GeodeticOrigin,
    Instance,
    RadioLayout,
    Session,
)
from skyhaul_opt.instance.schema import instance_json_schema

__all__ = [
    "APP_RADIOS",
    "GS_ID",
    "AltitudeBand",
    "Application",
    "FlightParameters",
    "GeodeticOrigin",
    "Instance",
    "RadioLayout",
    "Session",
    "check_sessions_feasible",
    "infeasible_sessions",
    "instance_document",
    "instance_from_document",
    "instance_json_schema",
    "read_instance",
    "write_instance",
]
