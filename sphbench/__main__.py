"""``python -m sphbench``: the command line (sphbench.cli)."""

import sys

from sphbench.cli import main

sys.exit(main())
