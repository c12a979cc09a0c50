"""``python -m drake_vs run SCENARIO.yaml --out DIR``."""

import sys

from drake_vs.cli import main

sys.exit(main())
