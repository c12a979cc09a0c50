"""A camera fixed in the world: the eye-to-hand camera (34.9, Fig. 34.15b) that
watches the arm's tool markers (layer 4).

``world_camera_config`` gives the ``CameraConfig`` that ``AddRgbdCamera`` (and
``drake_vs.loops.sensors.AddDiskCamera``) mounts on the plant's world frame
(``X_PB.base_frame = "world"``, with X_PB = X_WC and the color and depth sensors
at the body's origin, X_BC = X_BD = I, as for the wrist camera). ``look_at``
builds X_WC from an eye point and a point to look at, in Drake's camera axes
(+Z_C forward along the optical axis, +X_C right and +Y_C down in the image).

The default pose ``EYE_TO_HAND_X_WC``. At ``VIPER850_Q_READY`` the flange looks
straight down and the markers' frame M (``drake_vs.scenes.tool_markers``) is at
(0.48, 0, 0.65) m with its face toward −z of the world, so only a camera below
the face's plane sees the disks: the camera stands in front of the arm (+x of its
base), low, at ``EYE_TO_HAND_EYE_W`` = (1.0, 0, 0.15) m, and looks at the ready
markers, ``EYE_TO_HAND_AIM_W``. That is 0.72 m away, 46° off the face's normal
(the disks are foreshortened by cos 46° ≈ 0.7), with the arm above and behind the
plate, so none of it comes between the camera and the disks at the ready pose;
a 45° (vertical) field of view then covers about ±0.3 m around the ready
markers, room for the start and goal of a servo. The floor (z = 0) is below the
camera's view of them.
"""

import numpy as np
from pydrake.common.schema import Transform
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.sensors import CameraConfig

from drake_vs.checks import check_integer, check_positive, check_shape
from drake_vs.scenes.arm_station import RENDERER_NAME
from drake_vs.scenes.rgbd_camera import renderer_fields

__all__ = [
    "EYE_TO_HAND_AIM_W",
    "EYE_TO_HAND_EYE_W",
    "EYE_TO_HAND_X_WC",
    "look_at",
    "world_camera_config",
]

def look_at(p_W_eye, p_W_target, up_W=(0.0, 0.0, 1.0)):
    """The pose X_WC of a camera at ``p_W_eye`` looking at ``p_W_target``.

    Drake's camera axes: +Z_C points from the eye to the target, +X_C right and
    +Y_C down in the image, with "up" in the image as close to ``up_W`` as the
    optical axis allows (Y_C = −up_W projected off Z_C).

    Args:
        p_W_eye, p_W_target: (3,) points in the world [m].
        up_W: (3,) the world direction that is to appear up in the image.

    Returns:
        The RigidTransform X_WC.

    Raises:
        ValueError: if the points coincide, or ``up_W`` is (nearly) parallel to
            the optical axis (naming the argument).
    """
    p_W_eye = check_shape("p_W_eye", p_W_eye, (3,))
    p_W_target = check_shape("p_W_target", p_W_target, (3,))
    up_W = check_shape("up_W", up_W, (3,))
    forward = p_W_target - p_W_eye
    if np.linalg.norm(forward) < 1e-9:
        raise ValueError(f"p_W_target: must differ from p_W_eye, both "
                         f"{p_W_eye.tolist()}")
    z = forward / np.linalg.norm(forward)
    x = np.cross(z, up_W)
    if np.linalg.norm(x) < 1e-6 * max(np.linalg.norm(up_W), 1e-300):
        raise ValueError(f"up_W: must not be parallel to the optical axis "
                         f"{z.tolist()}, got {up_W.tolist()}")
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return RigidTransform(RotationMatrix(np.column_stack([x, y, z])), p_W_eye)


# The default eye-to-hand camera (module docstring).
EYE_TO_HAND_EYE_W = np.array([1.0, 0.0, 0.15])
EYE_TO_HAND_AIM_W = np.array([0.48, 0.0, 0.65])
EYE_TO_HAND_X_WC = look_at(EYE_TO_HAND_EYE_W, EYE_TO_HAND_AIM_W)


def world_camera_config(*, name, X_WC=EYE_TO_HAND_X_WC, width=640, height=480,
                        fov_y_deg=45.0, z_near=0.05, z_far=3.0, depth=True,
                        renderer=RENDERER_NAME):
    """A ``CameraConfig`` of an RGB-D camera fixed in the world at ``X_WC``.

    Args:
        name: the camera's name (the sensor is ``rgbd_sensor_{name}``).
        X_WC: RigidTransform, the camera's frame C in the world (Drake's camera
            axes, ``look_at``); default ``EYE_TO_HAND_X_WC``.
        width, height: the image size [px].
        fov_y_deg: the vertical field of view [deg], in (0, 180).
        z_near, z_far: the clipping (and depth) range [m], 0 < z_near < z_far.
        depth: whether the sensor renders depth.
        renderer: "vtk", "gl" or "auto" (``rgbd_camera.resolve_renderer``).

    Returns:
        The CameraConfig (``RenderEngineVtk`` by default), for
        ``AddRgbdCamera`` / ``AddDiskCamera`` with a plant and scene graph.

    Raises:
        ValueError: a bad argument, naming it.
    """
    if not isinstance(name, str) or not name:
        raise ValueError(f"name: must be a non-empty string, got {name!r}")
    if not isinstance(X_WC, RigidTransform):
        raise ValueError(f"X_WC: must be a RigidTransform, got {X_WC!r}")
    width = check_integer("width", width, minimum=1)
    height = check_integer("height", height, minimum=1)
    fov_y_deg = check_positive("fov_y_deg", fov_y_deg)
    if fov_y_deg >= 180.0:
        raise ValueError(f"fov_y_deg: must be < 180, got {fov_y_deg}")
    z_near = check_positive("z_near", z_near)
    z_far = check_positive("z_far", z_far)
    if not z_near < z_far:
        raise ValueError(f"z_far: must be > z_near = {z_near}, got {z_far}")
    X_PB = Transform(X_WC)
    X_PB.base_frame = "world"
    return CameraConfig(name=name, width=width, height=height,
                        focal=CameraConfig.FovDegrees(y=fov_y_deg), depth=bool(depth),
                        z_near=z_near, z_far=z_far, X_PB=X_PB,
                        **renderer_fields(renderer))
