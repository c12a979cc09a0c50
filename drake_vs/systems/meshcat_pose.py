"""Drawing a moving frame in Meshcat: a path's transform set from a pose port."""

from pydrake.systems.framework import LeafSystem

from drake_vs.checks import check_positive
from drake_vs.systems._ports import rigid_transform_value

__all__ = ["MeshcatPoseSetter"]


class MeshcatPoseSetter(LeafSystem):
    """Sets the transform of a Meshcat path to the pose on its input, every period.

    .. pydrake_system::

        name: MeshcatPoseSetter
        input_ports:
        - X_WB

    Whatever is drawn under ``path`` (in the frame B) moves with X_WB. Each
    ``SetTransform`` passes ``time_in_recording=t``, so a recording started with
    ``meshcat.StartRecording()`` animates it; a ``ForcedPublish`` sets it too.

    Args:
        meshcat: a pydrake.geometry.Meshcat.
        path: the Meshcat path of the frame (e.g. "/target").
        period: the publish period [s] (> 0).
    """

    def __init__(self, meshcat, path, *, period):
        super().__init__()
        self._meshcat, self._path = meshcat, str(path)
        self._pose_port = self.DeclareAbstractInputPort("X_WB", rigid_transform_value())
        self.DeclarePeriodicPublishEvent(check_positive("period", period), 0.0,
                                         self._Publish)
        self.DeclareForcedPublishEvent(self._Publish)

    def _Publish(self, context):
        self._meshcat.SetTransform(self._path, self._pose_port.Eval(context),
                                   time_in_recording=context.get_time())
