"""The conditional search: per-branch replanning walked in the belief."""
