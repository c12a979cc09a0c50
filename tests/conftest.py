"""Shared test settings: headless plots, the repository paths."""

import os
import pathlib

os.environ.setdefault("MPLBACKEND", "Agg")

REPO = pathlib.Path(__file__).resolve().parents[1]
DIAGRAMS = REPO / "diagrams"
VISP_DATA = REPO / "tests" / "data" / "visp"
