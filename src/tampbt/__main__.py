"""``python -m tampbt`` is the ``tampbt`` command."""

import sys

from tampbt.cli import main

sys.exit(main())
