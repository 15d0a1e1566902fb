"""tampbt.motion stage."""
