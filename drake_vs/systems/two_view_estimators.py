"""Two-view estimators as systems (34.6): the essential matrix between the current
and the desired image, and depths by triangulation from a stereo pair."""

import numpy as np

from drake_vs.estimation import estimate_essential, triangulate_stereo
from drake_vs.spatial import theta_u_from_rotation
from drake_vs.systems.estimators import (
    ImagePointEstimate,
    ImagePointEstimator,
    check_point_array,
)


class _Essential(ImagePointEstimate):
    """The essential matrix's estimate, its parts packed (finite)."""

    def __init__(self, s_star, min_parallax):
        super().__init__(len(s_star), [("theta_u", 3), ("translation_direction", 3),
                                       ("parallax", 1)])
        self._s_star, self._min_parallax = s_star, min_parallax

    def _Estimate(self, s, context):
        return estimate_essential(s, self._s_star, min_parallax=self._min_parallax)

    def _Parts(self, result, status):
        if result is None:
            return {"theta_u": np.zeros(3), "translation_direction": np.zeros(3),
                    "parallax": np.zeros(1)}
        values = {"theta_u": theta_u_from_rotation(result.R_CdC),
                  "translation_direction": result.p_CdC_direction,
                  "parallax": np.atleast_1d(result.parallax)}
        return {name: np.nan_to_num(np.asarray(value, dtype=float))
                for name, value in values.items()}


class _StereoDepth(ImagePointEstimate):
    """Triangulation, its parts packed (finite)."""

    def __init__(self, X_LR, n):
        super().__init__(n, [("points", 3 * n), ("depths", n), ("right_depths", n)],
                         extra_inputs=[("right_features", 2 * n)])
        self._X_LR = X_LR

    def _Estimate(self, s, context):
        s_right = self._extra_ports["right_features"].Eval(context).reshape(self._n, 2)
        return triangulate_stereo(s, s_right, self._X_LR)

    def _Parts(self, result, status):
        n = self._n
        if result is None:
            return {"points": np.zeros(3 * n), "depths": np.zeros(n),
                    "right_depths": np.zeros(n)}
        return {name: np.nan_to_num(np.asarray(getattr(result, field), dtype=float).ravel())
                for name, field in (("points", "p_LP"), ("depths", "Z_L"),
                                    ("right_depths", "Z_R"))}


class EssentialEstimator(ImagePointEstimator):
    """The current camera's rotation and translation direction relative to the
    desired one from the epipolar geometry of the matched points.

    .. pydrake_system::

        name: EssentialEstimator
        input_ports:
        - features
        - visibility (optional)
        output_ports:
        - theta_u
        - translation_direction
        - parallax
        - status
        - valid

    ``theta_u`` is θu of ᶜ*R_c, ``translation_direction`` the unit ᶜ*t_c (the
    scale is not observable), ``parallax`` the rotation-compensated median
    parallax [rad]. Near convergence the views differ by (almost) a rotation and
    the epipolar geometry degenerates: the status is then DEGENERATE and
    ``valid`` 0 — reported, not silently used (use the homography there). The
    rotation of a DEGENERATE result is still meaningful and is output.

    Args:
        desired_features: (2n,) s*, n ≥ 5 (non-coplanar points for an
            unambiguous E; a planar scene is AMBIGUOUS).
        min_parallax: ``estimate_essential``'s threshold [rad].
    """

    def __init__(self, *, desired_features, min_parallax=3e-3):
        s_star = check_point_array("desired_features",
                         np.asarray(desired_features, dtype=float).reshape(-1, 2), 2)
        super().__init__(_Essential(s_star, float(min_parallax)))


class StereoDepthEstimator(ImagePointEstimator):
    """Depths of matched points by triangulation from a calibrated stereo pair.

    .. pydrake_system::

        name: StereoDepthEstimator
        input_ports:
        - features
        - right_features
        - visibility (optional)
        output_ports:
        - points
        - depths
        - right_depths
        - status
        - valid

    ``features`` are the left image's points, ``right_features`` the same points
    in the right image; ``points`` (3n) the triangulated points in the left
    camera frame, ``depths`` their Z in the left camera (for L̂ of IBVS),
    ``right_depths`` in the right one. ``valid`` is 1 when every point is OK
    (not behind a camera, rays not parallel).

    Args:
        X_LR: (4, 4) or RigidTransform, the right camera in the left camera frame.
        num_points: n.
    """

    def __init__(self, *, X_LR, num_points):
        n = int(num_points)
        if n < 1:
            raise ValueError(f"num_points: expected at least one point, got {num_points}")
        X_LR = (X_LR.GetAsMatrix4() if hasattr(X_LR, "GetAsMatrix4")
                else np.asarray(X_LR, dtype=float))
        super().__init__(_StereoDepth(X_LR, n))
