"""``python -m skyhaul_opt`` is ``skyhaul``."""

import sys

from skyhaul_opt.cli import main

sys.exit(main())
