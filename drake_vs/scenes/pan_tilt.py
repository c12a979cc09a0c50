"""The pan-tilt head (``models/pan_tilt.urdf``), added to a MultibodyPlant (layer 4).

A 2-dof gaze-control robot (Handbook of Robotics ch. 34, Fig. 34.16): the joint
``pan`` turns about the base's vertical +z axis, the joint ``tilt`` about a
horizontal axis carried by the pan link; the camera rides on ``tilt_link``. The
model is parsed as ``package://drake_vs/pan_tilt.urdf``.

* q = (q_pan, q_tilt) = 0: the camera looks horizontally along +x of the base.
* q_pan > 0 turns the camera to the left (counter-clockwise seen from above);
  q_tilt > 0 tilts it up, q_tilt < 0 down (−π/2 looks straight down).
* Limits: pan ±170°, tilt −90° … +30°, both 2.0 rad/s (``PAN_TILT_POSITION_LOWER``,
  ``PAN_TILT_POSITION_UPPER``, ``PAN_TILT_VELOCITY_LIMITS``).

Camera mount: the URDF frame ``pan_tilt::camera_optical`` on ``tilt_link``,
``PAN_TILT_X_TC`` (0.05 m in front of the tilt axis, Drake's camera axes: +Z_C
forward, +X_C right, +Y_C down), so the camera's twist transform ᶜX_N from the
tilt link N is not the identity. The tilt axis is ``PAN_TILT_TILT_AXIS_HEIGHT``
above the base frame; at q = 0 the camera is at (0.05, 0, 0.20) in the base, and
its optical axis in the base is (cos q_tilt cos q_pan, cos q_tilt sin q_pan,
sin q_tilt).
"""

import math

import numpy as np

from drake_vs.models import AddWeldedModel

__all__ = [
    "AddPanTilt",
    "PAN_TILT_CAMERA_OFFSET",
    "PAN_TILT_POSITION_LOWER",
    "PAN_TILT_POSITION_UPPER",
    "PAN_TILT_TILT_AXIS_HEIGHT",
    "PAN_TILT_URL",
    "PAN_TILT_VELOCITY_LIMITS",
    "PAN_TILT_X_TC",
]

PAN_TILT_URL = "package://drake_vs/pan_tilt.urdf"

# Joint limits (pan, tilt), as in the URDF.
PAN_TILT_POSITION_LOWER = (math.radians(-170.0), math.radians(-90.0))
PAN_TILT_POSITION_UPPER = (math.radians(170.0), math.radians(30.0))
PAN_TILT_VELOCITY_LIMITS = (2.0, 2.0)  # [rad/s]

# Height [m] of the tilt axis above the base frame (the pan axis is its z axis).
PAN_TILT_TILT_AXIS_HEIGHT = 0.20
# Distance [m] of camera_optical in front of the tilt axis, along the optical axis.
PAN_TILT_CAMERA_OFFSET = 0.05

# Pose of the camera_optical frame C in tilt_link T: +Z_C = +x_T, +X_C = −y_T,
# +Y_C = −z_T, origin PAN_TILT_CAMERA_OFFSET along x_T.
PAN_TILT_X_TC = np.array([[0.0, 0.0, 1.0, PAN_TILT_CAMERA_OFFSET],
                          [-1.0, 0.0, 0.0, 0.0],
                          [0.0, -1.0, 0.0, 0.0],
                          [0.0, 0.0, 0.0, 1.0]])


def AddPanTilt(plant, parser=None, *, X_WB=None):
    """Adds the pan-tilt head (``pan_tilt``) and welds its ``base_link`` to the world.

    Call before ``plant.Finalize()``. The head has revolute joints ``pan`` and
    ``tilt`` (in that order in q), actuators ``pan_motor`` and ``tilt_motor``, the
    bodies ``base_link``, ``pan_link``, ``tilt_link`` and the camera mount frame
    ``camera_optical`` (module docstring).

    Args:
        plant: a MultibodyPlant (registered with a SceneGraph for geometry).
        parser: a Parser for ``plant``; by default a new one. ``package://drake_vs``
            is registered on it if it is not already.
        X_WB: pose of ``base_link`` in the world (default: identity).

    Returns:
        The ModelInstanceIndex of the head.
    """
    return AddWeldedModel(plant, parser, PAN_TILT_URL, "base_link", X_WB)
