"""The executor core: the outcome types, the run's configuration and state, the step runner.

The step runner (:mod:`executor.core.executor`) walks a plan and anchors symbols
through the resolver; the verification phases plug in through the port of
:mod:`executor.core.phases`, handed to it when it is built. Nothing here imports
a phase, a scenario, the CLI or a report.
"""
