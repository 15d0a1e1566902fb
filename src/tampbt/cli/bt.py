"""Subcommands of the `bt` stage (filled in by that stage's issue)."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add this stage's subcommands (none yet)."""
