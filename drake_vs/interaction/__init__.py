"""Estimates L̂ of the interaction matrix (layer 2)."""

from drake_vs.interaction.analytic import (
    INTERACTION_MODES,
    PointInteractionEstimator,
    with_interaction_mode,
)

__all__ = [
    "INTERACTION_MODES",
    "PointInteractionEstimator",
    "with_interaction_mode",
]
