"""Simulated worlds (pybullet scenarios) and their sensors; each scenario ships its PDDL."""
