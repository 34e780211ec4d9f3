"""The ``skyhaul`` subcommands by name, each with the help line ``skyhaul --help`` shows.

Each subcommand is a module of its own (``export-mission``: ``skyhaul_opt.cli.export_mission``).
Only the one being run is imported, so a command pays for its own dependencies and not for,
say, matplotlib's or the migration planner's.
"""

from __future__ import annotations

COMMANDS: dict[str, str] = {
    "solve": "solve an instance file",
    "verify": "verify a solution file",
    "plot": "draw a solution on a map",
    "migrate": "plan a collision-free migration between configurations",
    "export-mission": "write a migration plan as QGC .plan or .waypoints files, one per vehicle",
    "replay": "replay the adaptation loop over a scenario (monitor, re-plan, migrate)",
    "generate": "write a benchmark suite (deterministic in its seed)",
    "bench": "run the gap or sim benchmark over a suite",
    "schema": "print the JSON Schema of a file format",
    "capacity": "fit or sample the link capacity model",
}
