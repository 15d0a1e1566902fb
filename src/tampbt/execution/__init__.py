"""tampbt.execution stage."""
