"""Shared test settings: headless plots. (The repository paths are in
fixtures_paths.py.)"""

import os

os.environ.setdefault("MPLBACKEND", "Agg")
