"""tampbt.bt stage."""
