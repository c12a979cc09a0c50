"""A virtual camera sensor without rendering: exact projections of a point target."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem, ValueProducer

from drake_vs.features.points import project_points
from drake_vs.spatial import inverse_pose
from drake_vs.systems._ports import rigid_transform_value, to_matrix, to_rigid_transform


class PointProjector(LeafSystem):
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
    One projection per context is shared by all outputs.

    Args:
        p_OP: (N, 3) target points in the object frame O.
        X_WO: the target pose used when ``X_WO`` is not connected.
        camera: optional PinholeCamera whose image bounds define visibility.
    """

    def __init__(self, *, p_OP, X_WO=RigidTransform(), camera=None):
        super().__init__()
        p_OP = np.asarray(p_OP, dtype=float)
        if p_OP.ndim != 2 or p_OP.shape[1] != 3 or p_OP.shape[0] < 1:
            raise ValueError(f"PointProjector p_OP must have shape (N, 3), got {p_OP.shape}")
        if not np.all(np.isfinite(p_OP)):
            raise ValueError("PointProjector p_OP must be finite")
        self._p_OP = p_OP
        self._X_WO_default = to_matrix(X_WO)
        self._camera = camera
        n = p_OP.shape[0]
        self._X_WC_port = self.DeclareAbstractInputPort("X_WC", rigid_transform_value())
        self._X_WO_port = self.DeclareAbstractInputPort("X_WO", rigid_transform_value())
        self._projection = self.DeclareCacheEntry(
            description="projection",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(()), calc=self._CalcProjection),
            prerequisites_of_calc={self.all_input_ports_ticket()},
        )
        prerequisites = {self._projection.ticket()}
        self.DeclareVectorOutputPort(
            "features", 2 * n, lambda c, o: o.SetFromVector(self._get(c)[0]),
            prerequisites_of_calc=prerequisites)
        self.DeclareVectorOutputPort(
            "depths", n, lambda c, o: o.SetFromVector(self._get(c)[1]),
            prerequisites_of_calc=prerequisites)
        self.DeclareVectorOutputPort(
            "visibility", n, lambda c, o: o.SetFromVector(self._get(c)[2]),
            prerequisites_of_calc=prerequisites)
        self.DeclareAbstractOutputPort(
            "X_CO", rigid_transform_value,
            lambda c, o: o.set_value(to_rigid_transform(self._get(c)[3])),
            prerequisites_of_calc=prerequisites)

    @property
    def num_points(self):
        return self._p_OP.shape[0]

    def _get(self, context):
        return self._projection.Eval(context)

    def _CalcProjection(self, context, abstract_value):
        X_WC = to_matrix(self._X_WC_port.Eval(context))
        X_WO = (to_matrix(self._X_WO_port.Eval(context))
                if self._X_WO_port.HasValue(context) else self._X_WO_default)
        X_CO = inverse_pose(X_WC) @ X_WO
        s, Z = project_points(X_CO, self._p_OP)
        visible = Z > 0.0
        if self._camera is not None:
            visible &= self._camera.contains_normalized(s.reshape(-1, 2))
        abstract_value.set_value((s, Z, visible.astype(float), X_CO))
