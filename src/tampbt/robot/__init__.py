"""tampbt.robot stage."""
