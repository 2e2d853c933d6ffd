"""``anchorplan experiment robustness``: the scenarios under sensor faults, scored on truth.

The sweep runs every registered scenario (``executor.scenarios.SCENARIOS``) over
seeds and conditions of the four sensor-fault knobs (:mod:`.conditions`), one
task per run (:mod:`.sweep`: in-process, local worker processes or Ray), scores
each run against its world's evaluator-only truth (:mod:`.truth`, through the
scenario's ``truth`` entry point) and summarises true successes, false
successes and honest failures per scenario and condition (:mod:`.summary`,
:mod:`.markdown`, :mod:`.plot`).
"""
