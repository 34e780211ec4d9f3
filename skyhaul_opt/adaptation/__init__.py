"""The adaptation loop: monitor, re-plan, migrate (SkyHaul's operating control loop).

Scenario files (:mod:`.read`) -> the controller (:mod:`.controller`, a pure function of the
state) -> the replay (:mod:`.replay`, a discrete-event simulation on the scenario's clock).
"""
