"""The analytic choices of L̂ for image points (34.2.2).

- ``current``: L̂ = L(s, Z), recomputed at every step from the current features and
  depths;
- ``desired``: L̂ = L(s*, Z*), computed once and kept;
- ``mean``: L̂ = (L(s, Z) + L(s*, Z*)) / 2, recomputed at every step.

``PointInteractionEstimator`` does this for image points from (s, Z);
``with_interaction_mode`` for any feature function: of the target pose (L* at
X_CdO), or of measured points (L* at s*, Z*).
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


def with_interaction_mode(feature_function, mode, *goal_arguments):
    """The L̂ of ``mode`` for any feature function.

    Args:
        feature_function: (*arguments) → FeatureSet, its L being L_s at those
            arguments: a function of the target pose X_CO, or of measured points
            (s, Z), or of anything else. Functions that return (FeatureSet, flags)
            must be unwrapped by the caller.
        mode: one of INTERACTION_MODES.
        *goal_arguments: the arguments of ``feature_function`` at the goal, where
            L* = feature_function(*goal_arguments).L is taken once: the desired
            pose X_CdO, or the desired points and depths s*, Z*. Not used (may be
            left out) for "current".

    Returns:
        A function of the same arguments as ``feature_function``, giving its
        FeatureSet with the same s, s* and L̂ = L_s (current), L* (desired) or
        (L_s + L*) / 2 (mean).

    Raises:
        ValueError: an unknown mode, or no goal arguments for "desired" or "mean".
    """
    if mode not in INTERACTION_MODES:
        raise ValueError(f"unknown interaction mode {mode!r}; expected one of "
                         f"{INTERACTION_MODES}")
    if mode == "current":
        return feature_function
    if not goal_arguments:
        raise ValueError(f"interaction mode {mode!r} needs the goal arguments of the "
                         "feature function (where L* is taken)")
    L_star = feature_function(*goal_arguments).L

    def estimated(*arguments, **keywords):
        f = feature_function(*arguments, **keywords)
        return f._replace(L=L_star if mode == "desired" else 0.5 * (f.L + L_star))
    return estimated
