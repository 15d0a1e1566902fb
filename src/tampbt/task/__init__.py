"""tampbt.task stage."""
