"""Mission files for every migration of a replay (``skyhaul replay --export-missions``).

Each plan goes through the same steps as ``skyhaul export-mission``: the plan document is
validated as its file would be, then :func:`skyhaul_opt.export_missions` builds, checks and
renders the missions against the instance at the time of the migration. Everything is built
before anything is written.
"""

from __future__ import annotations

import json

from skyhaul_opt.adaptation.model import Scenario
from skyhaul_opt.adaptation.replay import Replay
from skyhaul_opt.adaptation.world import instance_at
from skyhaul_opt.errors import InputError
from skyhaul_opt.fileio import dumps_json
from skyhaul_opt.migration.plan_file import plan_document, plan_from_document
from skyhaul_opt.missions import MissionOptions, export_missions
from skyhaul_opt.missions.export import Export


def check_exportable(scenario: Scenario) -> None:
    """Refuse, before any work, a scenario whose instance has no geodetic origin."""
    if scenario.instance.origin is None:
        raise InputError(
            scenario.source,
            "instance.origin",
            'mission export needs the GS take-off point\'s lat, lon and AMSL (add "origin" to'
            " the instance)",
        )


def replay_exports(scenario: Scenario, replays: list[Replay]) -> dict[str, Export]:
    """The missions of every migration, by folder name (``METHOD-K``: to configuration K)."""
    exports = {}
    for run in replays:
        started = {e.configuration: e.t_s for e in run.events if e.makespan_s is not None}
        for k, plan in run.plans:
            name = f"{run.method}-{k}"
            document = json.loads(dumps_json(plan_document(plan)))
            plan_file = plan_from_document(document, f"plans/{name}.json")
            instance = instance_at(scenario, started[k])
            exports[name] = export_missions(instance, plan_file, "plan", MissionOptions())
    return exports
