"""The unified-planning engine ``anchorplan`` and its plans."""
