"""Runs conditional plans in worlds, grounding plan symbols through anchoring; the CLI."""
