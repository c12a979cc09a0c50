"""The analytic choices of L̂ for image points (34.2.2).

- ``current``: L̂ = L(s, Z), recomputed at every step from the current features and
  depths;
- ``desired``: L̂ = L(s*, Z*), computed once and kept;
- ``mean``: L̂ = (L(s, Z) + L(s*, Z*)) / 2, recomputed at every step.

``PointInteractionEstimator`` does this for image points from (s, Z);
``with_interaction_mode`` for any feature function of the target pose.
"""

import numpy as np

from drake_vs.features.points import point_interaction_matrix

INTERACTION_MODES = ("current", "desired", "mean")


class PointInteractionEstimator:
    """L̂ for N image points under one of INTERACTION_MODES.

    Args:
        mode: one of INTERACTION_MODES.
        s_star: (2N,) desired features.
        Z_star: (N,) desired depths (all > 0).
    """

    def __init__(self, mode, s_star, Z_star):
        if mode not in INTERACTION_MODES:
            raise ValueError(
                f"unknown interaction mode {mode!r}; expected one of {INTERACTION_MODES}")
        s_star = np.asarray(s_star, dtype=float)
        Z_star = np.asarray(Z_star, dtype=float)
        if s_star.ndim != 1 or s_star.size != 2 * Z_star.size:
            raise ValueError(
                f"desired features have {s_star.size} entries for {Z_star.size} depths;"
                " expected 2 per point")
        if not (np.all(np.isfinite(s_star)) and np.all(np.isfinite(Z_star))):
            raise ValueError("desired features and depths must be finite")
        if np.any(Z_star <= 0.0):
            raise ValueError("desired depths must be positive (points in front of the camera)")
        self.mode = mode
        self.num_features = s_star.size
        self.L_desired = point_interaction_matrix(s_star, Z_star)

    def __call__(self, s, Z):
        """Returns L̂ (..., 2N, 6) for the current features s and depths Z."""
        if self.mode == "desired":
            return np.broadcast_to(self.L_desired, np.shape(s)[:-1] + self.L_desired.shape)
        L_current = point_interaction_matrix(s, Z)
        if self.mode == "current":
            return L_current
        return 0.5 * (L_current + self.L_desired)


def with_interaction_mode(feature_function, mode, X_CdO):
    """The L̂ of ``mode`` for a feature function of the target pose.

    Args:
        feature_function: X_CO (4, 4) → FeatureSet (its L is L_s at X_CO).
        mode: one of INTERACTION_MODES.
        X_CdO: (4, 4) the desired pose, where L* = L_s(X_CdO) is taken once.

    Returns:
        X_CO → FeatureSet with the same s, s* and L̂ = L_s(X_CO) (current), L*
        (desired) or (L_s(X_CO) + L*) / 2 (mean).
    """
    if mode not in INTERACTION_MODES:
        raise ValueError(f"unknown interaction mode {mode!r}; expected one of "
                         f"{INTERACTION_MODES}")
    if mode == "current":
        return feature_function
    L_star = feature_function(np.asarray(X_CdO, dtype=float)).L

    def estimated(X_CO):
        f = feature_function(X_CO)
        return f._replace(L=L_star if mode == "desired" else 0.5 * (f.L + L_star))
    return estimated
