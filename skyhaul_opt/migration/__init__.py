"""Collision-free migration between configurations: M2BM, conflict colouring, three phases.

Data flow: :mod:`.moves` (who flies where, :mod:`.matching`) -> :mod:`.conflicts` ->
:mod:`.coloring` -> :mod:`.plan` (layers, timed trajectories) -> :mod:`.safety` (the
independent check) -> :mod:`.plan_file`.
"""

from skyhaul_opt.migration.plan import MigrationPlan, plan_migration
from skyhaul_opt.migration.plan_file import read_plan, write_plan
from skyhaul_opt.migration.safety import check_separation

__all__ = ["MigrationPlan", "check_separation", "plan_migration", "read_plan", "write_plan"]
