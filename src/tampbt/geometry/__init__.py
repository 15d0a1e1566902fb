"""tampbt.geometry stage."""
