"""The repository paths the tests read: the checkout, its shipped scenarios
(diagrams/*.yaml) and the ViSP reference traces."""

import pathlib

REPO = pathlib.Path(__file__).resolve().parents[1]
DIAGRAMS = REPO / "diagrams"
VISP_DATA = REPO / "tests" / "data" / "visp"
