"""Factored beliefs: the initial worlds, defined atoms, progression and splitting."""
