"""The tool markers: a small plate of four coloured disks on the Viper 850's flange,
for a fixed camera to watch (eye-to-hand, 34.9, Fig. 34.15b; layer 4).

The model is ``models/tool_markers.sdf`` (model ``tool_markers``, one link
``markers`` whose frame is M; its header documents M). The disks are the target
plate's four points scaled by 0.4, with its colours in its order (red, green,
blue, yellow), so ``FeatureDetector`` finds them with its default colours.

Mount. ``AddToolMarkers`` welds M to ``link6`` (the flange, DH frame 6) at
``VIPER850_X_6M = Trans_z(0.06)``: X_M = x6, Y_M = y6, +Z_M = z6, so the face looks
outward along the flange's axis, 0.06 m in front of the flange. The wrist camera's
body (``link6``'s box) ends at z6 = 0.05 and the plate's back face is at 0.056, so
they do not touch. The plate sits 0.006–0.01 m in front of ``camera_optical``
(z6 = 0.05), nearer than any wrist camera's ``z_near`` (0.05 m in the library), so
it is clipped from a wrist camera's images rather than filling them.
"""

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser

from drake_vs.models import ConfigureParser
from drake_vs.scenes.arm import TARGET_POINTS_O

__all__ = [
    "TOOL_MARKERS_URL",
    "TOOL_MARKER_DISK_RADIUS",
    "TOOL_MARKER_POINTS_M",
    "VIPER850_X_6M",
    "AddToolMarkers",
]

TOOL_MARKERS_URL = "package://drake_vs/tool_markers.sdf"

# The markers' four disk centres in M, in the target's order (red, green, blue,
# yellow): TARGET_POINTS_O scaled by 0.4, i.e. (±0.04, ±0.04, 0).
TOOL_MARKER_POINTS_M = 0.4 * TARGET_POINTS_O
TOOL_MARKER_DISK_RADIUS = 0.015

# Pose of the markers' frame M in link6 (= DH frame 6, the flange): 0.06 m out
# along z6, axes those of link6 (module docstring).
VIPER850_X_6M = np.array([[1.0, 0.0, 0.0, 0.0],
                          [0.0, 1.0, 0.0, 0.0],
                          [0.0, 0.0, 1.0, 0.06],
                          [0.0, 0.0, 0.0, 1.0]])


def AddToolMarkers(plant, parser=None, *, arm=None):
    """Adds the tool markers (``tool_markers``) and welds their frame M to the arm's
    ``link6`` at ``VIPER850_X_6M``.

    Call before ``plant.Finalize()``, after ``AddViper850``.

    Args:
        plant: a MultibodyPlant holding the Viper 850 (registered with a SceneGraph
            for geometry).
        parser: a Parser for ``plant``; by default a new one. ``package://drake_vs``
            is registered on it if it is not already.
        arm: the arm's ModelInstanceIndex (default: the instance named
            ``viper850``).

    Returns:
        The ModelInstanceIndex of the markers; their frame M is
        ``plant.GetFrameByName("markers", instance)``.
    """
    if parser is None:
        parser = Parser(plant)
    if not parser.package_map().Contains("drake_vs"):
        ConfigureParser(parser)
    if arm is None:
        arm = plant.GetModelInstanceByName("viper850")
    (instance,) = parser.AddModelsFromUrl(TOOL_MARKERS_URL)
    plant.WeldFrames(plant.GetFrameByName("link6", arm),
                     plant.GetFrameByName("markers", instance),
                     RigidTransform(VIPER850_X_6M))
    return instance
