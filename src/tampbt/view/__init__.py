"""Looking at runs: the live browser page (``tampbt run --view``), replays of recorded runs
(``tampbt view RUN_DIR``) and headless screenshots of both (docs/live.md)."""
