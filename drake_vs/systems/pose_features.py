"""Features computed from the target pose X_CO: PBVS (34.3) and any other layer-2
feature function of the pose (2.5-D, polar, spherical, … on the free camera)."""

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem

from drake_vs.checks import check_choice, check_integer
from drake_vs.control.diagnostics import condition_number
from drake_vs.control.law import DEFAULT_RCOND, pseudo_inverse
from drake_vs.features.pose import POSE_FEATURES, pose_feature
from drake_vs.systems._ports import (
    PackedLayout,
    export_split,
    rigid_transform_value,
    to_matrix,
)


class _FeatureValues(LeafSystem):
    """Computes the parts of ``layout`` packed from its inputs; the Diagrams below
    name them. ``inputs``: (name, size) pairs, size None for the abstract X_CO."""

    def __init__(self, function, k, rcond, inputs, layout):
        super().__init__()
        self._function, self._k, self._rcond = function, k, rcond
        self._layout = layout
        self._ports = []
        for name, size in inputs:
            if size is None:
                port = self.DeclareAbstractInputPort(name, rigid_transform_value())
                self._ports.append((name, port, to_matrix))
            else:
                port = self.DeclareVectorInputPort(name, size)
                self._ports.append((name, port, lambda value: value))
        self.DeclareVectorOutputPort("values", self._layout.size, self._Calc)

    def _Calc(self, context, output):
        f = self._function(*(convert(port.Eval(context))
                             for _, port, convert in self._ports))
        L = np.asarray(f.L, dtype=float).reshape(self._k, 6)
        L_pinv, rank, sv = pseudo_inverse(L, self._rcond)
        self._layout.write(
            output, features=np.asarray(f.s, dtype=float).reshape(self._k),
            desired_features=np.asarray(f.s_star, dtype=float).reshape(self._k),
            interaction_matrix=L.ravel(), interaction_matrix_pinv=L_pinv.ravel(),
            condition_number=(condition_number(sv, rank),))


def _build_features(diagram, function, num_features, rcond, inputs):
    if not callable(function):
        raise TypeError("feature_function must be callable and return a FeatureSet")
    k = check_integer("num_features", num_features, minimum=1)
    layout = PackedLayout([("features", k), ("desired_features", k),
                           ("interaction_matrix", 6 * k),
                           ("interaction_matrix_pinv", 6 * k), ("condition_number", 1)])
    builder = DiagramBuilder()
    values = builder.AddNamedSystem(
        "values", _FeatureValues(function, k, float(rcond), inputs, layout))
    for name, _ in inputs:
        builder.ExportInput(values.GetInputPort(name), name)
    export_split(builder, values.GetOutputPort("values"), layout)
    builder.BuildInto(diagram)


class FeaturesFromPose(Diagram):
    """A feature vector computed from the target pose, with its interaction matrix
    and the matrix's pseudo-inverse.

    .. pydrake_system::

        name: FeaturesFromPose
        input_ports:
        - X_CO
        output_ports:
        - features
        - desired_features
        - interaction_matrix
        - interaction_matrix_pinv
        - condition_number

    ``feature_function(X_CO)`` (a 4×4 pose of the target in the camera frame,
    measured or estimated) returns a ``FeatureSet`` (s, s*, L_s) of
    ``num_features`` features; the matrices are k×6 and 6×k, row-major. A
    non-finite s (a point behind the camera, say) reaches the controller, which
    then reports FEATURES_LOST; the pseudo-inverse never sees a NaN.

    Args:
        feature_function: X_CO (4, 4) → FeatureSet, a layer-2 function.
        num_features: k.
        rcond: relative pseudo-inverse threshold.
    """

    def __init__(self, *, feature_function, num_features, rcond=DEFAULT_RCOND):
        super().__init__()
        _build_features(self, feature_function, num_features, rcond, [("X_CO", None)])


class FeaturesFromVectors(Diagram):
    """A feature vector computed from measured vectors (a homography's partial
    pose, say), with its interaction matrix and the matrix's pseudo-inverse.

    .. pydrake_system::

        name: FeaturesFromVectors
        input_ports:
        - (one per entry of input_sizes)
        output_ports:
        - features
        - desired_features
        - interaction_matrix
        - interaction_matrix_pinv
        - condition_number

    ``feature_function(*inputs)`` receives the input vectors in the order of
    ``input_sizes`` and returns a ``FeatureSet`` of ``num_features`` features.

    Args:
        input_sizes: [(name, size), ...] of the vector input ports.
        feature_function: (*vectors) → FeatureSet, a layer-2 function.
        num_features: k.
        rcond: relative pseudo-inverse threshold.
    """

    def __init__(self, *, input_sizes, feature_function, num_features,
                 rcond=DEFAULT_RCOND):
        super().__init__()
        inputs = [(str(name), check_integer(f"input_sizes[{name!r}]", size, minimum=1))
                  for name, size in input_sizes]
        if not inputs:
            raise ValueError("input_sizes: must list at least one (name, size)")
        _build_features(self, feature_function, num_features, rcond, inputs)


class PoseFeatures(FeaturesFromPose):
    """The pose features of PBVS, with their interaction matrix and its inverse.

    .. pydrake_system::

        name: PoseFeatures
        input_ports:
        - X_CO
        output_ports:
        - features
        - desired_features
        - interaction_matrix
        - interaction_matrix_pinv
        - condition_number

    With ``feature="cto"``: s = (ᶜt_o, θu), s* = (ᶜ*t_o, 0) (34.22–34.23); with
    ``feature="cstar_tc"``: s = (ᶜ*t_c, θu), s* = 0 (34.24–34.25); θu is that of
    ᶜ*R_c in both. The matrices are 6×6, row-major. ``X_CO`` is the target pose in
    the camera frame, measured (PointProjector) or estimated.

    Args:
        feature: ``cto`` or ``cstar_tc``.
        X_CdO: the desired target pose in the camera frame, ᶜ*M_o.
        rcond: relative pseudo-inverse threshold.
    """

    def __init__(self, *, feature, X_CdO, rcond=DEFAULT_RCOND):
        check_choice("feature", feature, POSE_FEATURES)
        X_CdO = to_matrix(X_CdO)
        super().__init__(
            feature_function=lambda X_CO: pose_feature(feature, X_CO, X_CdO),
            num_features=6, rcond=rcond)
