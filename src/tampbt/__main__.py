"""``python -m tampbt`` is the ``tampbt`` command."""

import sys

try:
    from tampbt.cli import entry_point
except KeyboardInterrupt:  # Ctrl-C in the first milliseconds
    print("interrupted", file=sys.stderr)
    sys.exit(130)

entry_point()
