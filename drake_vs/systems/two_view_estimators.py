"""Two-view estimators as systems (34.6): the essential matrix between the current
and the desired image, and depths by triangulation from a stereo pair."""

import numpy as np

from drake_vs.estimation import estimate_essential, triangulate_stereo
from drake_vs.spatial import theta_u_from_rotation
from drake_vs.systems.estimators import ImagePointEstimator, check_point_array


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
        super().__init__(len(s_star))
        self._s_star, self._min_parallax = s_star, float(min_parallax)
        for name, size, field in (("theta_u", 3, "R_CdC"),
                                  ("translation_direction", 3, "p_CdC_direction"),
                                  ("parallax", 1, "parallax")):
            self.DeclareVectorOutputPort(
                name, size, self._MakeCalc(field),
                prerequisites_of_calc={self._estimate.ticket()})
        self._DeclareStatusPorts()

    def _Estimate(self, s, context):
        return estimate_essential(s, self._s_star, min_parallax=self._min_parallax)

    def _MakeCalc(self, field):
        def calc(context, output):
            result, status = self._estimate.Eval(context)
            if result is None:
                value = np.zeros(output.size())
            elif field == "R_CdC":
                value = theta_u_from_rotation(result.R_CdC)
            else:
                value = np.atleast_1d(getattr(result, field))
            output.SetFromVector(np.nan_to_num(np.asarray(value, dtype=float)))
        return calc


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
        super().__init__(n, extra_inputs=[("right_features", 2 * n)])
        self._X_LR = (X_LR.GetAsMatrix4() if hasattr(X_LR, "GetAsMatrix4")
                      else np.asarray(X_LR, dtype=float))
        for name, size, field in (("points", 3 * n, "p_LP"), ("depths", n, "Z_L"),
                                  ("right_depths", n, "Z_R")):
            self.DeclareVectorOutputPort(
                name, size, self._MakeCalc(field),
                prerequisites_of_calc={self._estimate.ticket()})
        self._DeclareStatusPorts()

    def _Estimate(self, s, context):
        s_right = self._extra_ports["right_features"].Eval(context).reshape(self._n, 2)
        return triangulate_stereo(s, s_right, self._X_LR)

    def _MakeCalc(self, field):
        def calc(context, output):
            result, _ = self._estimate.Eval(context)
            value = (np.zeros(output.size()) if result is None
                     else np.asarray(getattr(result, field), dtype=float).ravel())
            output.SetFromVector(np.nan_to_num(value))
        return calc
