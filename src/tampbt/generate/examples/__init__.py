"""Example output of the behavior tree generator (see docs/generate.md)."""
