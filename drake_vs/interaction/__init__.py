"""Estimates L̂ of the interaction matrix (layer 2): analytic (34.2.2) or from
the motions observed (34.2.9)."""

from drake_vs.interaction.analytic import (
    INTERACTION_MODES,
    PointInteractionEstimator,
    with_interaction_mode,
)
from drake_vs.interaction.numerical import (
    PROBE_PATTERNS,
    batch_interaction,
    batch_interaction_pinv,
    broyden_update,
    probe_twists,
)

__all__ = [
    "INTERACTION_MODES",
    "PROBE_PATTERNS",
    "PointInteractionEstimator",
    "batch_interaction",
    "batch_interaction_pinv",
    "broyden_update",
    "probe_twists",
    "with_interaction_mode",
]
