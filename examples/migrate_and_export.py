"""Re-plan after the applications move, plan a collision-free migration, export PX4 missions.

Run from the repository root::

    python examples/migrate_and_export.py --out /tmp/skyhaul-missions

The paper's exp3: the configuration before and after the applications moved, each solved with
two-step; the migration (M2BM, altitude layers, three phases) is checked by the independent
safety checker; the mission files (QGC ``.plan`` for PX4, hold synchronization) are read back
strictly before they are written.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import skyhaul_opt as sk


def main(out: Path) -> None:
    """Solve both configurations, plan the migration, write the missions into ``out``."""
    before = sk.read_instance("instances/paper/exp3-before.json")
    after = sk.read_instance("instances/paper/exp3-after.json")
    old = sk.solve(before, "two-step")
    new = sk.solve(after, "two-step")
    old.raise_for_status()
    new.raise_for_status()
    plan = sk.plan_migration(after, old.configuration, new.configuration)
    print(
        f"{len(plan.moves.moves)} vehicles, layers {plan.layers_used}, makespan"
        f" {plan.makespan:.1f} s, closest approach {plan.safety.min_separation:.1f} m"
    )
    with tempfile.TemporaryDirectory() as folder:
        sk.write_plan(plan, Path(folder) / "plan.json")
        plan_file = sk.read_plan(Path(folder) / "plan.json")
    options = sk.MissionOptions(firmware="px4", sync="hold")
    export = sk.export_missions(after, plan_file, "plan", options)
    written = sk.write_export(export, out)
    print(f"{len(written)} files written to {out}: {', '.join(p.name for p in written)}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("example-missions"))
    main(parser.parse_args().out)
