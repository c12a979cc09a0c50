"""One model instance's positions → the pose of one frame in another (layer 3)."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem


class FramePoseFromPositions(LeafSystem):
    """Outputs X_AB, the pose of frame B in frame A, for the positions q of one
    model instance of a plant.

    .. pydrake_system::

        name: FramePoseFromPositions
        input_ports:
        - position
        output_ports:
        - X_AB (named by ``output_name``)

    The plant need not be in the diagram (a kinematic arm) and its other model
    instances stay at their default positions, so A and B should be moved only by
    ``model_instance`` (e.g. A = the camera on the arm, B = a welded target). The
    system keeps a private plant context (not cloned with the diagram context).

    Args:
        plant: a finalized MultibodyPlant.
        model_instance: the instance whose nq positions arrive on ``position``.
        frame_A, frame_B: frames of ``plant``.
        output_name: the output port's name (default "X_AB").
    """

    def __init__(self, *, plant, model_instance, frame_A, frame_B, output_name="X_AB"):
        super().__init__()
        if not plant.is_finalized():
            raise ValueError("FramePoseFromPositions needs a finalized MultibodyPlant")
        self._plant, self._instance = plant, model_instance
        self._frames = (frame_A, frame_B)
        self._plant_context = plant.CreateDefaultContext()
        self._q = self.DeclareVectorInputPort("position", plant.num_positions(model_instance))
        self.DeclareAbstractOutputPort(
            output_name, lambda: AbstractValue.Make(RigidTransform()), self._Calc)

    def _Calc(self, context, output):
        output.set_value(self.CalcPose(self._q.Eval(context)))

    def CalcPose(self, q):
        """X_AB at the instance positions ``q``."""
        self._plant.SetPositions(self._plant_context, self._instance,
                                 np.asarray(q, dtype=float))
        return self._plant.CalcRelativeTransform(self._plant_context, *self._frames)
