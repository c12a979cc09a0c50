"""Each scheme of the free camera's loop, batched: the same layer-2 feature
functions the scheme's systems call (InteractionMatrixEstimator, PoseFeatures,
FeaturesFromPose, FeaturesFromVectors), on a leading axis of N samples.

``scheme_features(batch)`` returns ``features(X_CO, s, Z) -> SchemeSample``: X_CO
(N, 4, 4) the target poses, s (N, 2n) and Z (N, n) the projected points as the
point sensor measures them.
"""

import typing

import numpy as np

from drake_vs.features.hybrid import hybrid_25d_feature, hybrid_tc_xg_feature
from drake_vs.features.polar import polar_features_from_points
from drake_vs.features.pose import pose_feature
from drake_vs.features.spherical import spherical_features_from_points
from drake_vs.interaction.analytic import PointInteractionEstimator, with_interaction_mode
from drake_vs.loops import scheme_configs as configs

__all__ = ["SchemeSample", "scheme_features"]


class SchemeSample(typing.NamedTuple):
    """The scheme's outputs for N samples: s, s* (N, k), L̂ (N, k, 6) and the L_e
    that ServoDiagnostics is given (N, k, 6), or None where the scheme gives it
    none (the pose-based schemes)."""

    s: np.ndarray
    s_star: np.ndarray
    L: np.ndarray
    L_e: np.ndarray | None


def _formed(s, Z):
    """Where InteractionMatrixEstimator forms L̂: s, Z finite and every Z > 0 (it
    outputs zeros elsewhere, whose pseudo-inverse is zero and cond inf)."""
    with np.errstate(invalid="ignore", over="ignore"):
        finite = np.isfinite(np.sum(s * s, axis=-1) + np.sum(Z * Z, axis=-1))
    return finite & (np.min(Z, axis=-1) > 0.0)


def _estimate(estimator, s, Z):
    """InteractionMatrixEstimator's L̂ of (s, Z), batched."""
    if estimator.mode == "desired":  # L(s*, Z*), whatever is measured.
        return np.broadcast_to(estimator.L_desired, s.shape + (6,))
    formed = _formed(s, Z)
    if formed.all():
        return estimator(s, Z)
    L = estimator(np.where(formed[:, None], s, 0.0), np.where(formed[:, None], Z, 1.0))
    return np.where(formed[:, None, None], L, 0.0)


def _ibvs_points(config, goal):
    s_star, Z_star = goal.s_star, goal.Z_star
    estimator = PointInteractionEstimator(config.interaction, s_star, Z_star)
    current = PointInteractionEstimator("current", s_star, Z_star)
    own_L_e = (config.interaction, config.depth) == ("current", "measured")

    def features(X_CO, s, Z):
        depths = Z if config.depth == "measured" else np.broadcast_to(Z_star, Z.shape)
        L = _estimate(estimator, s, depths)
        L_e = L if own_L_e else _estimate(current, s, Z)
        return SchemeSample(s, np.broadcast_to(s_star, s.shape), L, L_e)
    return features


def _pose_based(function):
    def features(X_CO, s, Z):
        f = function(X_CO)
        return SchemeSample(f.s, np.broadcast_to(f.s_star, f.s.shape), f.L, None)
    return features


def _image_features(function, config, goal):
    """An image-feature scheme (image_feature_schemes): L̂ of its mode, L_e the
    current L of the same features."""
    s_star, Z_star = goal.s_star, goal.Z_star

    def current(s, Z):
        return function(s, Z, s_star, Z_star)
    estimated = with_interaction_mode(current, config.interaction, s_star, Z_star)

    def features(X_CO, s, Z):
        f = estimated(s, Z)
        L = np.broadcast_to(f.L, f.s.shape + (6,))
        L_e = L if config.interaction == "current" else current(s, Z).L
        return SchemeSample(f.s, np.broadcast_to(f.s_star, f.s.shape), L, L_e)
    return features


def _polar(s, Z, s_star, Z_star):
    return polar_features_from_points(s, Z, s_star, Z_star, invalid="nan")[0]


def _spherical(s, Z, s_star, Z_star):
    return spherical_features_from_points(s, Z, s_star, Z_star, invalid="nan")


def scheme_features(config, goal):
    """The batched feature function of scheme ``config`` toward ``goal``."""
    X_CdO = goal.X_CdO.GetAsMatrix4()
    centre = goal.p_OP.mean(axis=0)
    if isinstance(config, configs.IbvsPoints):
        return _ibvs_points(config, goal)
    if isinstance(config, configs.PbvsCto):
        return _pose_based(lambda X_CO: pose_feature("cto", X_CO, X_CdO))
    if isinstance(config, configs.PbvsCstarTc):
        return _pose_based(lambda X_CO: pose_feature("cstar_tc", X_CO, X_CdO))
    if isinstance(config, configs.Hybrid25d):
        return _pose_based(lambda X_CO: hybrid_25d_feature(X_CO, X_CdO, centre))
    if isinstance(config, configs.HybridTcXg):
        return _pose_based(lambda X_CO: hybrid_tc_xg_feature(X_CO, X_CdO, centre))
    if isinstance(config, configs.IbvsPolar):
        return _image_features(_polar, config, goal)
    if isinstance(config, configs.IbvsSpherical):
        return _image_features(_spherical, config, goal)
    raise ValueError(f"scheme: {type(config).__name__} is not run by the batched engine")

