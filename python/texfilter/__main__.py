"""`python -m texfilter SWEEP.toml`: the `texfilter-sweep` command line."""

import sys

from .sweeps import main

sys.exit(main())
