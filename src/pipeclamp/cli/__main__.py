"""``python -m pipeclamp.cli``: the same as the ``pipeclamp`` command."""

import sys

from . import main

sys.exit(main())
