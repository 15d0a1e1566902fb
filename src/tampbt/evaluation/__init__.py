"""Evaluation: robustness campaigns (perturbed runs, strategies side by side, statistics),
on local worker processes or a Ray cluster. ``tampbt campaign``; docs/campaign.md."""
