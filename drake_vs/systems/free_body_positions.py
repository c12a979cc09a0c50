"""A pose → the positions q of a plant whose only joint is one free body's (layer 3)."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_vs.systems._ports import rigid_transform_value

__all__ = ["FreeBodyPositions"]


class FreeBodyPositions(LeafSystem):
    """Outputs the positions q of ``plant`` that put its free ``body`` at the pose
    X_WB read on the input.

    .. pydrake_system::

        name: FreeBodyPositions
        input_ports:
        - X_WB
        output_ports:
        - position

    ``X_WB`` is a RigidTransform (abstract), ``position`` the plant's whole q
    (nq of the plant: [qw, qx, qy, qz, x, y, z] for a plant with nothing but the
    one free body, as Drake orders a quaternion floating joint). q is computed by
    the plant itself (``SetFreeBodyPose`` then ``GetPositions``), so the order is
    Drake's whatever it is. Feed it to ``MultibodyPositionToGeometryPose(plant)``
    to pose the body's geometry from any pose source (a moving target). The
    plant's other positions stay at their defaults. The system keeps a private
    plant context (not cloned with the diagram context); it has no state.

    Args:
        plant: a finalized MultibodyPlant.
        body: a body of ``plant`` that is free (a floating base).
    """

    def __init__(self, *, plant, body):
        super().__init__()
        if not plant.is_finalized():
            raise ValueError("FreeBodyPositions plant: must be finalized")
        if not body.is_floating_base_body():
            raise ValueError(f"FreeBodyPositions body: {body.name()!r} is not a free "
                             f"(floating) body of the plant")
        self._plant, self._body = plant, body
        self._plant_context = plant.CreateDefaultContext()
        self._X_WB = self.DeclareAbstractInputPort("X_WB", rigid_transform_value())
        self.DeclareVectorOutputPort(
            "position", BasicVector(plant.num_positions()), self._CalcPositions)

    def CalcPositions(self, X_WB):
        """The plant's q, (nq,), with ``body`` at the RigidTransform ``X_WB``."""
        self._plant.SetFreeBodyPose(self._plant_context, self._body, X_WB)
        return np.array(self._plant.GetPositions(self._plant_context))

    def _CalcPositions(self, context, output):
        output.SetFromVector(self.CalcPositions(self._X_WB.Eval(context)))
