"""A virtual camera sensor without rendering: exact projections of a point target."""

import numpy as np
from pydrake.math import RigidTransform
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem

from drake_vs.checks import check_shape
from drake_vs.features.points import project_points
from drake_vs.systems._ports import PackedLayout, export_split, rigid_transform_value


class _Projection(LeafSystem):
    """The projection itself; PointProjector names its packed output's parts."""

    def __init__(self, p_OP, X_WO, camera, layout):
        super().__init__()
        self._p_OP = p_OP
        self._X_WO_default = X_WO
        self._camera = camera
        self._layout = layout
        self._X_WC_port = self.DeclareAbstractInputPort("X_WC", rigid_transform_value())
        self._X_WO_port = self.DeclareAbstractInputPort("X_WO", rigid_transform_value())
        self.DeclareVectorOutputPort(
            "measurement", layout.size, self._CalcMeasurement,
            prerequisites_of_calc={self.all_input_ports_ticket()})
        self.DeclareAbstractOutputPort(
            "X_CO", rigid_transform_value, self._CalcPose,
            prerequisites_of_calc={self.all_input_ports_ticket()})

    def _X_CO(self, context):
        X_WO = (self._X_WO_port.Eval(context)
                if self._X_WO_port.HasValue(context) else self._X_WO_default)
        return self._X_WC_port.Eval(context).InvertAndCompose(X_WO)

    def _CalcPose(self, context, output):
        output.set_value(self._X_CO(context))

    def _CalcMeasurement(self, context, output):
        s, Z = project_points(self._X_CO(context).GetAsMatrix4(), self._p_OP)
        visible = Z > 0.0
        if self._camera is not None:
            visible &= self._camera.contains_normalized(s.reshape(-1, 2))
        self._layout.write(output, features=s, depths=Z, visibility=visible)


class PointProjector(Diagram):
    """Projects the points of a target into a pinhole camera.

    .. pydrake_system::

        name: PointProjector
        input_ports:
        - X_WC
        - X_WO (optional)
        output_ports:
        - features
        - depths
        - visibility
        - X_CO

    ``features`` is s = (x_1, y_1, …, x_N, y_N) in normalised coordinates (zeros for
    a point behind the camera), ``depths`` the Z of each point in the camera frame,
    ``visibility`` 1 for a point with Z > 0 that falls inside the image (when a
    camera model is given) and 0 otherwise, and ``X_CO`` the target pose in the
    camera frame (ground truth, for PBVS). ``X_WO`` defaults to the pose given at
    construction when the port is not connected (a moving target connects it).
    One projection per context is shared by the first three outputs.

    Args:
        p_OP: (N, 3) target points in the object frame O.
        X_WO: the target pose used when ``X_WO`` is not connected.
        camera: optional PinholeCamera whose image bounds define visibility.
    """

    def __init__(self, *, p_OP, X_WO=RigidTransform(), camera=None):
        super().__init__()
        p_OP = check_shape("PointProjector p_OP", p_OP, (None, 3))
        if p_OP.shape[0] < 1:
            raise ValueError("PointProjector p_OP: needs at least one point")
        self.num_points = p_OP.shape[0]
        n = self.num_points
        layout = PackedLayout([("features", 2 * n), ("depths", n), ("visibility", n)])
        builder = DiagramBuilder()
        projection = builder.AddNamedSystem(
            "projection", _Projection(p_OP, X_WO, camera, layout))
        for name in ("X_WC", "X_WO"):
            builder.ExportInput(projection.GetInputPort(name), name)
        export_split(builder, projection.GetOutputPort("measurement"), layout)
        builder.ExportOutput(projection.GetOutputPort("X_CO"), "X_CO")
        builder.BuildInto(self)
