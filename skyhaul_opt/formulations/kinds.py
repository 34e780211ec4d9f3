"""Node kinds of the MILP tables: the GS sites first, then the applications, then the sites.

With one GS (the ``ground_station`` form) node 0 is the GS; an instance that lists its
``ground_stations`` has one GS node per site, in the instance's order. ``ANY_GS`` stands for
"whichever GS node the route reaches" where a session's terminal is a GS and there are several.
"""

GS, APP, SITE = 0, 1, 2
ANY_GS = -1
