"""tampbt.scenarios stage."""
