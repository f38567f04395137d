"""python3 -m lucy_kappa: see cli.py."""

import sys

from .cli import main

sys.exit(main())
