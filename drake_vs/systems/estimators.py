"""3-D parameters from images (34.6) as systems that sit between a feature detector
and a controller: the target pose by PnP, the partial pose by a homography."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem, ValueProducer

from drake_vs.estimation import (
    EstimationStatus,
    decompose_homography,
    estimate_homography,
    estimate_pose_pnp,
)
from drake_vs.checks import check_shape
from drake_vs.systems._ports import PackedLayout, export_split, rigid_transform_value


def check_point_array(name, values, dim):
    """A finite (n ≥ 1, dim) array of points."""
    values = check_shape(name, values, (None, dim))
    if len(values) == 0:
        raise ValueError(f"{name}: expected at least one point")
    return values


class ImagePointEstimate(LeafSystem):
    """features (+ extra inputs) (+ visibility) → one estimate per context, its
    vector parts packed in the ``estimate`` output; an ImagePointEstimator names them.

    A subclass gives ``_Estimate(s, context)`` (a layer-2 result with a status) and
    ``_Parts(result, status)`` ({name: values} of ``parts``; ``result`` is None when
    a point is not visible); ``status`` and ``valid`` are packed last. With
    ``shared=True`` the estimate is kept in a cache entry (``EvalEstimate``), for
    an abstract output that reads it too.

    Args:
        num_points: n.
        parts: [(name, size), ...] of the vector outputs before status and valid.
        extra_inputs: [(name, size), ...] of vector inputs between ``features``
            and ``visibility``.
        shared: whether to keep the estimate in a cache entry.
    """

    def __init__(self, num_points, parts, extra_inputs=(), shared=False):
        super().__init__()
        self._n = num_points
        self.layout = PackedLayout([*parts, ("status", 1), ("valid", 1)])
        self._s_port = self.DeclareVectorInputPort("features", 2 * num_points)
        self._extra_ports = {name: self.DeclareVectorInputPort(name, size)
                             for name, size in extra_inputs}
        self._visibility_port = self.DeclareVectorInputPort("visibility", num_points)
        if shared:
            cache = self.DeclareCacheEntry(
                description="estimate",
                value_producer=ValueProducer(
                    allocate=lambda: AbstractValue.Make(()),
                    calc=lambda context, value: value.set_value(
                        self._CalcEstimate(context))),
                prerequisites_of_calc={self.all_input_ports_ticket()})
            self.EvalEstimate = cache.Eval
            self.estimate_ticket = cache.ticket()
        else:
            self.EvalEstimate = self._CalcEstimate
            self.estimate_ticket = self.all_input_ports_ticket()
        self.DeclareVectorOutputPort("estimate", self.layout.size, self._CalcPacked,
                                     prerequisites_of_calc={self.estimate_ticket})

    def _CalcEstimate(self, context):
        """(result, status); (None, TOO_FEW_POINTS) when a point is not visible."""
        s = self._s_port.Eval(context).reshape(self._n, 2)
        if (self._visibility_port.HasValue(context)
                and not np.min(self._visibility_port.Eval(context)) >= 0.5):
            return None, EstimationStatus.TOO_FEW_POINTS
        result = self._Estimate(s, context)
        return result, result.status

    def _CalcPacked(self, context, output):
        result, status = self.EvalEstimate(context)
        self.layout.write(output, **self._Parts(result, status),
                          status=(float(status),),
                          valid=(1.0 if status == EstimationStatus.OK else 0.0,))


class ImagePointEstimator(Diagram):
    """An image-point estimator: one ImagePointEstimate, its inputs exported in
    order, then its outputs named in ``abstract_outputs`` as they are, then the
    parts of its packed ``estimate`` output split by a Demultiplexer and exported
    under their names (so every vector output comes from one Python callback)."""

    def __init__(self, estimate, abstract_outputs=()):
        super().__init__()
        builder = DiagramBuilder()
        estimate = builder.AddNamedSystem("estimate", estimate)
        for i in range(estimate.num_input_ports()):
            port = estimate.get_input_port(i)
            builder.ExportInput(port, port.get_name())
        for name in abstract_outputs:
            builder.ExportOutput(estimate.GetOutputPort(name), name)
        export_split(builder, estimate.GetOutputPort("estimate"), estimate.layout)
        builder.BuildInto(self)


class _Pose(ImagePointEstimate):
    """PnP; X_CO and the packed parts read one cached estimate."""

    def __init__(self, p_OP, method):
        super().__init__(len(p_OP), [("reprojection_rms", 1)], shared=True)
        self._p_OP, self._method = p_OP, method
        self.DeclareAbstractOutputPort(
            "X_CO", rigid_transform_value, self._CalcPose,
            prerequisites_of_calc={self.estimate_ticket})

    def _Estimate(self, s, context):
        return estimate_pose_pnp(self._p_OP, s, method=self._method)

    def _CalcPose(self, context, output):
        result, status = self.EvalEstimate(context)
        output.set_value(RigidTransform(result.X_CO) if status == EstimationStatus.OK
                         else RigidTransform())

    def _Parts(self, result, status):
        return {"reprojection_rms": (result.rms if status == EstimationStatus.OK
                                     else 0.0,)}


_HOMOGRAPHY_PARTS = (("theta_u", 3, "theta_u"),
                     ("translation_over_d", 3, "p_CdC_over_d"),
                     ("normal", 3, "n_star"),
                     ("depth_ratio", 1, "rho_Z_reference"),
                     ("reference_point", 2, "s_reference"))


class _Homography(ImagePointEstimate):
    """The homography's fit and decomposition, its parts packed."""

    def __init__(self, s_star, hint, reference):
        super().__init__(len(s_star), [(name, size) for name, size, _ in _HOMOGRAPHY_PARTS])
        self._s_star, self._hint, self._reference = s_star, hint, reference
        self._defaults = {"theta_u": np.zeros(3), "translation_over_d": np.zeros(3),
                          "normal": hint, "depth_ratio": np.ones(1),
                          "reference_point": reference}

    def _Estimate(self, s, context):
        fit = estimate_homography(s, self._s_star)
        if fit.status != EstimationStatus.OK:
            return decompose_homography(np.eye(3))._replace(status=fit.status)
        return decompose_homography(fit.H, n_star_hint=self._hint, s=s,
                                    s_star=self._s_star,
                                    reference_s_star=self._reference)

    def _Parts(self, result, status):
        if status != EstimationStatus.OK:
            return self._defaults
        return {name: np.atleast_1d(np.asarray(getattr(result, field), dtype=float))
                for name, _, field in _HOMOGRAPHY_PARTS}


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
        estimate_pose_pnp(p_OP, np.zeros((len(p_OP), 2)), method=method)  # Checks.
        super().__init__(_Pose(p_OP, method), abstract_outputs=["X_CO"])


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
        hint = np.asarray(n_star_hint, dtype=float).reshape(3)
        reference = (s_star.mean(axis=0) if reference_s_star is None
                     else np.asarray(reference_s_star, dtype=float).reshape(2))
        super().__init__(_Homography(s_star, hint, reference))
