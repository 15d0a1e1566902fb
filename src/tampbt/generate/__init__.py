"""tampbt.generate stage."""
