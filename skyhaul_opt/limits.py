"""The physically sane ranges of every number in the toolkit's files and options.

A value outside its range is refused by the reader (or the command line) with one line naming
the field, before any work. The ranges are wide enough for any real deployment and narrow
enough that no solver meets overflow, absurd work or meaningless precision (an angle of
``1e308`` degrees has no fractional part left). ``docs/formats.md`` lists them.
"""

from __future__ import annotations

# Local coordinates and lengths (m). 100 km is far beyond any 60 GHz relay chain a fleet can
# fly (a relay hop is at most a few hundred metres), and keeps every distance exact in floats.
MAX_COORDINATE_M = 100_000.0

# Angles people and generators write in instance files (degrees): two turns either way, so that
# a bearing written as a sum (a base plus a spread, 400 = 40) is still accepted.
MAX_INSTANCE_ANGLE_DEG = 720.0
# Yaws programs write in solution and plan files (degrees): ten turns either way, so that an
# unwrapped sum of a yaw and an offset is still accepted.
MAX_YAW_DEG = 3600.0

# Altitudes above the GS take-off point (m): small UAV operations stay far below 1 km.
MAX_ALTITUDE_M = 1_000.0
# Geodetic take-off altitude above sea level (m): the Dead Sea shore to the highest airfields.
MIN_AMSL_M = -500.0
MAX_AMSL_M = 9_000.0

# Traffic (Mbps): 100 Gbps per session is two orders of magnitude above a 60 GHz link.
MAX_DEMAND_MBPS = 100_000.0

# Flight (m/s, m).
MAX_HORIZONTAL_SPEED_MPS = 100.0
MAX_CLIMB_RATE_MPS = 50.0
MAX_SAFETY_DISTANCE_M = 1_000.0

# Fleet and plan sizes.
MAX_FLEET = 10_000
# More ground-station sites than this is a generated file gone wrong, not an incident.
MAX_GROUND_STATIONS = 64
# A GS uplink (Mbps): 1 Tbps is beyond any fibre drop an incident gets.
MAX_UPLINK_MBPS = 1_000_000.0
MAX_LAYER_INDEX = 1_000
# Plan times (s): a migration of more than a day is not a migration.
MAX_PLAN_TIME_S = 86_400.0

# Free text in files (characters).
MAX_NAME_LENGTH = 200
MAX_DESCRIPTION_LENGTH = 10_000
