"""skyhaul_opt: plan and re-plan an airborne 60 GHz mmWave UAV backhaul.

Data flows through the subpackages in this order::

    instance file -> instance/ (typed Instance) -> heuristics/, formulations/ (solvers)
      -> configuration/ (Configuration, Solution) -> verifier/ (VerificationReport)
      -> plotting/, cli/ (reports, pictures, files)
"""

__version__ = "0.1.0"
