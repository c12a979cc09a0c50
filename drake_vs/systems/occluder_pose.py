"""Where an occluder stands: in front of a point of a (moving) target during a
time window, far away otherwise."""

from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from drake_vs.checks import check_non_negative, check_shape
from drake_vs.systems._ports import rigid_transform_value

__all__ = ["OccluderPose"]

# Where the occluder waits outside its window: far below the floor, out of every
# camera's z_far.
_AWAY = RigidTransform([0.0, 0.0, -100.0])


class OccluderPose(LeafSystem):
    """Outputs the pose X_WB of an occluder's centre: X_WO · p_OB during
    [start, start + duration), far away (100 m below the floor) otherwise.

    .. pydrake_system::

        name: OccluderPose
        input_ports:
        - X_WO
        output_ports:
        - X_WB

    Args:
        p_OB: (3,) the occluder's centre in the target's frame O (e.g. a disk's
            centre raised toward the camera along +Z_O).
        start, duration: the window [s] (≥ 0).
    """

    def __init__(self, *, p_OB, start, duration):
        super().__init__()
        self._X_OB = RigidTransform(check_shape("p_OB", p_OB, (3,)))
        self._start = check_non_negative("start", start)
        self._end = self._start + check_non_negative("duration", duration)
        self._X_WO = self.DeclareAbstractInputPort("X_WO", rigid_transform_value())
        self.DeclareAbstractOutputPort("X_WB", rigid_transform_value, self._Calc)

    def _Calc(self, context, output):
        if self._start <= context.get_time() < self._end:
            output.set_value(self._X_WO.Eval(context).multiply(self._X_OB))
        else:
            output.set_value(_AWAY)
