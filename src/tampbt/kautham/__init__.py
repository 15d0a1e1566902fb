"""Kautham problem files, control sets and ktmpb TAMP configurations (docs/kautham.md)."""
