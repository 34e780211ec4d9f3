"""Node kinds of the MILP tables: node 0 is the GS, then the applications, then the sites."""

GS, APP, SITE = 0, 1, 2
