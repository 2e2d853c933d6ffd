"""Validation at the belief level, with a world-by-world cross-check."""
