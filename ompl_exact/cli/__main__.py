"""``python -m ompl_exact.cli``: the ``ompl-exact`` command."""

import sys

from ompl_exact.cli import main

sys.exit(main())
