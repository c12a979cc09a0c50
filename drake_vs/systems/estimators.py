"""3-D parameters from images (34.6) as systems that sit between a feature detector
and a controller: the target pose by PnP, the partial pose by a homography."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem, ValueProducer

from drake_vs.estimation import (
    EstimationStatus,
    decompose_homography,
    estimate_homography,
    estimate_pose_pnp,
)
from drake_vs.checks import check_shape
from drake_vs.systems._ports import rigid_transform_value


def check_point_array(name, values, dim):
    """A finite (n ≥ 1, dim) array of points."""
    values = check_shape(name, values, (None, dim))
    if len(values) == 0:
        raise ValueError(f"{name}: expected at least one point")
    return values


class ImagePointEstimator(LeafSystem):
    """features (+ visibility) → one estimate per context, in a cache entry."""

    def __init__(self, num_points, extra_inputs=()):
        super().__init__()
        self._n = num_points
        self._s_port = self.DeclareVectorInputPort("features", 2 * num_points)
        self._extra_ports = {name: self.DeclareVectorInputPort(name, size)
                             for name, size in extra_inputs}
        self._visibility_port = self.DeclareVectorInputPort("visibility", num_points)
        self._estimate = self.DeclareCacheEntry(
            description="estimate",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(()), calc=self._CalcCache),
            prerequisites_of_calc={port.ticket() for port in (
                self._s_port, self._visibility_port, *self._extra_ports.values())})

    def _CalcCache(self, context, value):
        s = self._s_port.Eval(context).reshape(self._n, 2)
        if (self._visibility_port.HasValue(context)
                and not np.min(self._visibility_port.Eval(context)) >= 0.5):
            value.set_value((None, EstimationStatus.TOO_FEW_POINTS))
            return
        result = self._Estimate(s, context)
        value.set_value((result, result.status))

    def _DeclareStatusPorts(self):
        self.DeclareVectorOutputPort("status", 1, self._CalcStatus,
                                     prerequisites_of_calc={self._estimate.ticket()})
        self.DeclareVectorOutputPort("valid", 1, self._CalcValid,
                                     prerequisites_of_calc={self._estimate.ticket()})

    def _CalcStatus(self, context, output):
        output.SetAtIndex(0, float(self._estimate.Eval(context)[1]))

    def _CalcValid(self, context, output):
        ok = self._estimate.Eval(context)[1] == EstimationStatus.OK
        output.SetAtIndex(0, 1.0 if ok else 0.0)


class PoseEstimator(ImagePointEstimator):
    """The target pose X_CO from its image points and its model, by PnP.

    .. pydrake_system::

        name: PoseEstimator
        input_ports:
        - features
        - visibility (optional)
        output_ports:
        - X_CO
        - reprojection_rms
        - status
        - valid

    ``features`` are the n points' normalised coordinates (x_1, y_1, …), in the
    order of ``p_OP``. ``status`` is an EstimationStatus code; ``valid`` is 1 when
    it is OK (and every point is visible), else 0 — connect it to the
    controller's ``visibility`` so that a failed estimate stops the camera.
    When not valid, ``X_CO`` holds identity and ``reprojection_rms`` 0.

    Args:
        p_OP: (n, 3) model points in the target frame O.
        method: ``estimate_pose_pnp``'s method ("auto", "ippe", "epnp",
            "iterative").
    """

    def __init__(self, *, p_OP, method="auto"):
        p_OP = check_point_array("p_OP", p_OP, 3)
        super().__init__(len(p_OP))
        self._p_OP, self._method = p_OP, method
        estimate_pose_pnp(p_OP, np.zeros((len(p_OP), 2)), method=method)  # Checks.
        self.DeclareAbstractOutputPort(
            "X_CO", rigid_transform_value, self._CalcPose,
            prerequisites_of_calc={self._estimate.ticket()})
        self.DeclareVectorOutputPort("reprojection_rms", 1, self._CalcRms,
                                     prerequisites_of_calc={self._estimate.ticket()})
        self._DeclareStatusPorts()

    def _Estimate(self, s, context):
        return estimate_pose_pnp(self._p_OP, s, method=self._method)

    def _CalcPose(self, context, output):
        result, status = self._estimate.Eval(context)
        output.set_value(RigidTransform(result.X_CO) if status == EstimationStatus.OK
                         else RigidTransform())

    def _CalcRms(self, context, output):
        result, status = self._estimate.Eval(context)
        output.SetAtIndex(0, result.rms if status == EstimationStatus.OK else 0.0)


class HomographyEstimator(ImagePointEstimator):
    """The partial pose between the current and the desired image from the
    homography of the target plane (34.26–34.29), for 2.5-D servoing.

    .. pydrake_system::

        name: HomographyEstimator
        input_ports:
        - features
        - visibility (optional)
        output_ports:
        - theta_u
        - translation_over_d
        - normal
        - depth_ratio
        - reference_point
        - status
        - valid

    From the current points ``features`` and the constant desired points:
    ``theta_u`` = θu of ᶜ*R_c (the current camera's rotation in the desired frame,
    as in the pose features), ``translation_over_d`` = ᶜ*t_c/d*, ``normal`` = n*,
    ``depth_ratio`` = ρ_Z = Z/Z* of the reference point and ``reference_point``
    its current image (x, y); the reference point is the plane point seen at
    ``reference_s_star`` in the desired image (default: the centroid of s*).
    Among the decomposition's solutions the one whose normal is closest to
    ``n_star_hint`` is kept. ``valid`` is 1 when the status is OK; when not, the
    outputs are identity / zeros / ρ_Z = 1.

    Args:
        desired_features: (2n,) s* (normalised).
        n_star_hint: (3,) the plane normal expected in the desired camera frame.
        reference_s_star: (2,) or None.
    """

    def __init__(self, *, desired_features, n_star_hint=(0.0, 0.0, 1.0),
                 reference_s_star=None):
        s_star = check_point_array("desired_features",
                         np.asarray(desired_features, dtype=float).reshape(-1, 2), 2)
        super().__init__(len(s_star))
        self._s_star = s_star
        self._hint = np.asarray(n_star_hint, dtype=float).reshape(3)
        self._reference = (s_star.mean(axis=0) if reference_s_star is None
                           else np.asarray(reference_s_star, dtype=float).reshape(2))
        for name, size, field in (("theta_u", 3, "theta_u"),
                                  ("translation_over_d", 3, "p_CdC_over_d"),
                                  ("normal", 3, "n_star"),
                                  ("depth_ratio", 1, "rho_Z_reference"),
                                  ("reference_point", 2, "s_reference")):
            self.DeclareVectorOutputPort(
                name, size, self._MakeCalc(field),
                prerequisites_of_calc={self._estimate.ticket()})
        self._DeclareStatusPorts()

    def _Estimate(self, s, context):
        fit = estimate_homography(s, self._s_star)
        if fit.status != EstimationStatus.OK:
            return decompose_homography(np.eye(3))._replace(status=fit.status)
        return decompose_homography(fit.H, n_star_hint=self._hint, s=s,
                                    s_star=self._s_star,
                                    reference_s_star=self._reference)

    def _MakeCalc(self, field):
        defaults = {"theta_u": np.zeros(3), "p_CdC_over_d": np.zeros(3),
                    "n_star": self._hint, "rho_Z_reference": 1.0,
                    "s_reference": self._reference}

        def calc(context, output):
            result, status = self._estimate.Eval(context)
            value = (getattr(result, field) if status == EstimationStatus.OK
                     else defaults[field])
            output.SetFromVector(np.atleast_1d(np.asarray(value, dtype=float)))
        return calc
