"""Perceptual anchoring: percepts, fuzzy grounding, anchors, Find/Track/Reacquire.

Knows nothing of pybullet or of planning; it works on percepts from any source.
"""
