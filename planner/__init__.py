"""Conditional planning for contingent PDDL problems, on top of unified-planning.

The only package of anchorplan that imports ``unified_planning``.
"""
