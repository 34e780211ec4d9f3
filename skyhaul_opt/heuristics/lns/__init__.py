"""Beyond the paper: chains sized to their radios and a verified local search (``--method lns``).

The data flow: :mod:`.sized_chain` (the exact one-chain builder) -> :mod:`.moves` (operators on
a :class:`~skyhaul_opt.heuristics.working.Working` configuration, each verified) ->
:mod:`.search` (the anytime loop that runs them from two-step's configuration).
"""
