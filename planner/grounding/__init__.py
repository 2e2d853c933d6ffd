"""Grounding: a unified-planning problem to a ground task of bit-set states."""
