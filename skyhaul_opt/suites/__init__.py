"""Benchmark suites: deterministic instance generators (``skyhaul generate``).

- :mod:`.small`: tiny instances for the optimality-gap benchmark against the exact MILP;
- :mod:`.medium`: loaded instances (3-8 applications, few GS radios) for gaps against bounds;
- :mod:`.paradise`: the paper's large-scale simulation (14 zones x 10 topologies x 5/10/20
  applications) on a documented synthetic stand-in for the town's evacuation zones;
- :mod:`.generate`: the registry, and writing a suite folder.
"""

from skyhaul_opt.suites.generate import SUITES, generate_suite, read_suite, write_suite

__all__ = ["SUITES", "generate_suite", "read_suite", "write_suite"]
