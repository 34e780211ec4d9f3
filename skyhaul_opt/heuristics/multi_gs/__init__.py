"""Several ground stations by decomposition: each application to one GS, two-step per GS.

Data flow: the sites in use -> :mod:`.assignment` (each application to one GS: fewest chain
relays, within GS radio and uplink capacities, a small MILP) -> :mod:`.site_problem` (one
single-GS instance per used site, centred on it; the solution lifted back into the instance's
frame) -> :mod:`.greedy` (which candidate sites to use: add the one that saves the most relays,
while one does; every merged configuration through the verifier).
"""
