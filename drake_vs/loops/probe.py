"""An arm's camera image, rendered and detected at any q: what teaching (34.7) and
hand–eye calibration need before a run."""

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from drake_vs.loops.sensors import AddDiskCamera
from drake_vs.scenes.arm_station import AddArmStation

__all__ = ["RenderedProbe"]


class RenderedProbe:
    """A kinematic arm station with a camera and a disk detector, posed by q.

    Args:
        camera_config: the CameraConfig (on the arm or in the world).
        camera: the detector's intrinsics (a PinholeCamera).
        q_initial: (6,) the arm's q until ``detect`` sets one.
        station_options: AddArmStation's other arguments (``X_WO``,
            ``moving_target``, ``tool_markers``).
        distortion: the camera's LensDistortion (AddDiskCamera's), or None.
    """

    def __init__(self, *, camera_config, camera, q_initial, distortion=None,
                 **station_options):
        builder = DiagramBuilder()
        self.station = AddArmStation(builder, q_initial=q_initial, **station_options)
        _, self._detector, _ = AddDiskCamera(
            builder, config=camera_config, camera=camera, plant=self.station.plant,
            scene_graph=self.station.scene_graph, distortion=distortion)
        builder.ExportInput(self.station.velocity_command, "unused_velocity")
        self._diagram = builder.Build()
        self._context = self._diagram.CreateDefaultContext()
        self._diagram.get_input_port(0).FixValue(self._context, np.zeros(len(q_initial)))
        self._integrator = self._diagram.GetSubsystemByName("velocity_integrator")

    def detect(self, q):
        """The detector's ``features``, ``visibility`` and ``depths`` (copies) in
        the image rendered with the arm at q."""
        self._integrator.set_integral_value(
            self._integrator.GetMyMutableContextFromRoot(self._context), q)
        context = self._detector.GetMyContextFromRoot(self._context)
        return {name: self._detector.GetOutputPort(name).Eval(context).copy()
                for name in ("features", "visibility", "depths")}
