"""unified-planning loaded in pieces, when first used: off the start-up path of a plan."""
