"""PBVS pose features from the target pose X_CO (34.3)."""

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem

from drake_vs.control.diagnostics import condition_number
from drake_vs.control.law import DEFAULT_RCOND, pseudo_inverse
from drake_vs.features.pose import POSE_FEATURES, pose_feature
from drake_vs.systems._ports import export_split, rigid_transform_value, to_matrix

_PARTS = (("features", 6), ("desired_features", 6), ("interaction_matrix", 36),
          ("interaction_matrix_pinv", 36), ("condition_number", 1))


class _PoseFeatureValues(LeafSystem):
    """Computes the packed parts of _PARTS; PoseFeatures names them."""

    def __init__(self, feature, X_CdO, rcond):
        super().__init__()
        self._feature = feature
        self._X_CdO = to_matrix(X_CdO)
        self._rcond = rcond
        self._X_CO_port = self.DeclareAbstractInputPort("X_CO", rigid_transform_value())
        self.DeclareVectorOutputPort("values", sum(n for _, n in _PARTS), self._Calc)

    def _Calc(self, context, output):
        f = pose_feature(self._feature, to_matrix(self._X_CO_port.Eval(context)), self._X_CdO)
        L_pinv, rank, sv = pseudo_inverse(f.L, self._rcond)
        output.SetFromVector(np.concatenate([
            f.s, f.s_star, f.L.ravel(), L_pinv.ravel(), [condition_number(sv, rank)]]))


class PoseFeatures(Diagram):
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
        super().__init__()
        if feature not in POSE_FEATURES:
            raise ValueError(
                f"unknown pose feature {feature!r}; expected one of {POSE_FEATURES}")
        builder = DiagramBuilder()
        values = builder.AddNamedSystem(
            "values", _PoseFeatureValues(feature, X_CdO, float(rcond)))
        builder.ExportInput(values.GetInputPort("X_CO"), "X_CO")
        export_split(builder, values.GetOutputPort("values"), _PARTS)
        builder.BuildInto(self)
