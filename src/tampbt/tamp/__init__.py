"""tampbt.tamp stage."""
