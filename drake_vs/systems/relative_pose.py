"""Two poses in one frame → the pose of one in the other (layer 3)."""

from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from drake_vs.systems._ports import rigid_transform_value

__all__ = ["RelativePose"]


class RelativePose(LeafSystem):
    """Outputs X_AB = X_WA⁻¹ · X_WB, the pose of frame B in frame A, from the poses
    of both in a common frame W (e.g. X_CO from a camera's X_WC and a moving
    target's X_WO).

    .. pydrake_system::

        name: RelativePose
        input_ports:
        - X_WA (named by ``input_names[0]``)
        - X_WB (named by ``input_names[1]``)
        output_ports:
        - X_AB (named by ``output_name``)

    No state; direct feedthrough from both inputs (abstract RigidTransforms).

    Args:
        input_names: the names of the two input ports (default ("X_WA", "X_WB")).
        output_name: the output port's name (default "X_AB").
    """

    def __init__(self, *, input_names=("X_WA", "X_WB"), output_name="X_AB"):
        super().__init__()
        name_A, name_B = (str(name) for name in input_names)
        if name_A == name_B:
            raise ValueError(f"input_names: two different names, got {input_names!r}")
        self._X_WA = self.DeclareAbstractInputPort(name_A, rigid_transform_value())
        self._X_WB = self.DeclareAbstractInputPort(name_B, rigid_transform_value())
        self.DeclareAbstractOutputPort(
            str(output_name), lambda: AbstractValue.Make(RigidTransform()), self._Calc,
            prerequisites_of_calc={self._X_WA.ticket(), self._X_WB.ticket()})

    def _Calc(self, context, output):
        output.set_value(self._X_WA.Eval(context).InvertAndCompose(
            self._X_WB.Eval(context)))
