"""Trade-offs between fleet size and service: the relays-vs-lambda curve (``--pareto``)."""
