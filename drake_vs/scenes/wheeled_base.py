"""The wheeled base of 34.10 drawn in a SceneGraph, posed from its pose ports, with
a camera frame an RgbdSensor can ride on (layer 4).

The base is a kinematic ``UnicycleBase`` (drake_vs/systems/unicycle_base.py), not
a plant, so its geometry is posed the way the moving target's is
(drake_vs/scenes/moving_target.py): two small MultibodyPlants of their own
(continuous, not in the builder), each with ONE free body and registered with the
SceneGraph under its own source name, and for each a ``FreeBodyPositions`` →
``MultibodyPositionToGeometryPose`` chain onto the SceneGraph's source pose port:

    X_WB ──▶ FreeBodyPositions ──q──▶ MultibodyPositionToGeometryPose ──▶ SceneGraph
    X_WC ──▶ FreeBodyPositions ──q──▶ MultibodyPositionToGeometryPose ──▶ SceneGraph

* ``{name}_base_plant`` holds the body ``base`` (frame B): the chassis box and two
  wheels (cylinders of the wheel radius on the axle, at ±b/2 along y_B).
* ``{name}_camera_plant`` holds the model instance ``{name}`` with the body
  ``camera`` whose frame is the camera frame C itself (Drake's camera convention:
  z_C forward, x_C right, y_C down); it carries the camera's housing and the mast
  below it, both BEHIND the optical centre (z_C < 0), so that a camera mounted on
  C never sees them.

A camera frame is a frame of a body of a plant registered with the SceneGraph,
so Drake's ``ApplyCameraConfig`` mounts an RgbdSensor on it as on any robot's
frame: ``CameraConfig(X_PB=Transform(base_frame=f"{name}::camera"))`` with
``plant=`` the camera plant (``WheeledBaseGeometry.camera_base_frame``,
``.camera_plant``; ``AddRgbdCamera(builder, config, plant=..., scene_graph=...)``).
The sensor's pose then comes from the SceneGraph's frame kinematics, which the
``X_WC`` port drives: the camera moves with the base.
"""

import dataclasses
import math

import numpy as np
from pydrake.geometry import Box, Cylinder, SceneGraph
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import SpatialInertia, UnitInertia, default_model_instance
from pydrake.systems.framework import DiagramBuilder

from drake_vs.checks import check_positive
from drake_vs.scenes.moving_target import ConnectPosedBody, MovingBody, check_pose_port
from drake_vs.systems.unicycle_base import UnicycleBase

__all__ = ["AddWheeledBaseGeometry", "AddWheeledBaseGeometryFor",
           "WheeledBaseGeometry"]

CHASSIS_RGBA = (0.55, 0.55, 0.6, 1.0)   # Unsaturated: no disk colour matches it.
WHEEL_RGBA = (0.1, 0.1, 0.1, 1.0)
CAMERA_RGBA = (0.2, 0.2, 0.25, 1.0)


@dataclasses.dataclass
class WheeledBaseGeometry:
    """What ``AddWheeledBaseGeometry`` put in the builder.

    Attributes:
        base: the chassis' MovingBody (its plant, the body ``base``, frame B).
        camera: the camera's MovingBody (its plant, the body ``camera``, frame C).
        camera_plant: ``camera.plant``: pass it as ``plant=`` to ApplyCameraConfig.
        camera_base_frame: ``"{name}::camera"``, the ``X_PB.base_frame`` of a
            CameraConfig for a camera at C.
    """

    base: MovingBody
    camera: MovingBody
    camera_plant: MultibodyPlant
    camera_base_frame: str


def AddWheeledBaseGeometry(builder, *, scene_graph, X_WB, X_WC, wheel_radius=0.1,
                           axle_width=0.4, mast_height=0.6, name="wheeled_base"):
    """Adds the base's geometry, posed from the ports ``X_WB`` and ``X_WC``, to
    ``scene_graph`` (module docstring).

    Args:
        builder: the DiagramBuilder holding ``scene_graph`` and the ports' systems.
        scene_graph: a SceneGraph in ``builder``.
        X_WB: an output port of a RigidTransform: the base frame B (axle midpoint,
            on the floor), e.g. ``UnicycleBase``'s ``X_WB``.
        X_WC: an output port of a RigidTransform: the camera frame C, e.g.
            ``UnicycleBase``'s ``X_WC``.
        wheel_radius, axle_width, mast_height [m]: the drawing's dimensions
            (> 0): the UnicycleBase's (``AddWheeledBaseGeometryFor`` passes them).
        name: names the systems (``{name}_base_*``, ``{name}_camera_*``), the plants
            and the camera's model instance; unique in the builder.

    Returns:
        WheeledBaseGeometry.

    Raises:
        ValueError: as ``AddMovingTarget`` (a builder, scene graph or port of the
            wrong kind, a used ``name``), or a dimension ≤ 0 (naming it), or a
            mast too short for the chassis under it.
    """
    caller = "AddWheeledBaseGeometry"
    if not isinstance(builder, DiagramBuilder):
        raise ValueError(f"{caller} builder: must be a DiagramBuilder, got {builder!r}")
    if not isinstance(scene_graph, SceneGraph):
        raise ValueError(f"{caller} scene_graph: must be a SceneGraph, got "
                         f"{scene_graph!r}")
    for port_name, port in (("X_WB", X_WB), ("X_WC", X_WC)):
        check_pose_port(caller, port_name, port)
    r = check_positive(f"{caller} wheel_radius", wheel_radius)
    b = check_positive(f"{caller} axle_width", axle_width)
    h = check_positive(f"{caller} mast_height", mast_height)
    chassis_top = 2.0 * r + 0.05
    if not h > chassis_top + 0.05:
        raise ValueError(f"{caller} mast_height: must be > {chassis_top + 0.05:g} m "
                         f"(the chassis top 2 wheel_radius + 0.05 m, plus 5 cm), got "
                         f"{h:g} m")
    if not isinstance(name, str) or not name:
        raise ValueError(f"{caller} name: must be a non-empty string, got {name!r}")
    for part in ("base", "camera"):
        for suffix in ("_positions", "_geometry_pose"):
            if builder.HasSubsystemNamed(f"{name}_{part}{suffix}"):
                raise ValueError(f"{caller} name: {name!r} is already used in the "
                                 f"builder (it has a system "
                                 f"{name}_{part}{suffix!r})")

    base_plant, base_body = _new_plant(f"{name}_base", scene_graph, "base", None)
    _draw_chassis(base_plant, base_body, r, b, chassis_top)
    camera_plant, camera_body = _new_plant(f"{name}_camera", scene_graph, "camera",
                                           name)
    _draw_camera(camera_plant, camera_body, h - chassis_top)
    base = ConnectPosedBody(builder, scene_graph, base_plant, base_body, X_WB, f"{name}_base")
    camera = ConnectPosedBody(builder, scene_graph, camera_plant, camera_body, X_WC,
                      f"{name}_camera")
    return WheeledBaseGeometry(base=base, camera=camera, camera_plant=camera_plant,
                               camera_base_frame=f"{name}::camera")


def AddWheeledBaseGeometryFor(builder, *, scene_graph, base, name="wheeled_base"):
    """``AddWheeledBaseGeometry`` for a ``UnicycleBase`` in ``builder``: its ports
    and dimensions."""
    if not isinstance(base, UnicycleBase):
        raise ValueError(f"AddWheeledBaseGeometryFor base: must be a UnicycleBase, "
                         f"got {base!r}")
    return AddWheeledBaseGeometry(
        builder, scene_graph=scene_graph, X_WB=base.GetOutputPort("X_WB"),
        X_WC=base.GetOutputPort("X_WC"), wheel_radius=base.wheel_radius,
        axle_width=base.axle_width, mast_height=base.mast_height, name=name)


def _new_plant(name, scene_graph, body_name, model_instance):
    """An empty continuous plant ``{name}_plant`` registered with ``scene_graph``,
    with one free body ``body_name`` (in a new model instance if one is named).
    Its mass and inertia are never used (no dynamics); any valid ones will do."""
    plant = MultibodyPlant(0.0)
    plant.set_name(f"{name}_plant")
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    instance = (plant.AddModelInstance(model_instance) if model_instance
                else default_model_instance())
    body = plant.AddRigidBody(body_name, instance, SpatialInertia(
        1.0, np.zeros(3), UnitInertia.SolidBox(0.1, 0.1, 0.1)))
    return plant, body


def _draw_chassis(plant, body, r, b, top):
    """The chassis box (from 0.05 m above the floor to ``top``) and the two wheels
    (cylinders of radius r, 4 cm wide, their axes along y_B at height r)."""
    bottom = 0.05
    plant.RegisterVisualGeometry(
        body, RigidTransform([0.0, 0.0, 0.5 * (bottom + top)]),
        Box(1.4 * b, b - 0.06, top - bottom), "chassis", np.array(CHASSIS_RGBA))
    for side, y in (("right", -b / 2), ("left", b / 2)):
        plant.RegisterVisualGeometry(
            body, RigidTransform(RotationMatrix.MakeXRotation(math.pi / 2), [0, y, r]),
            Cylinder(r, 0.04), f"{side}_wheel", np.array(WHEEL_RGBA))
    plant.Finalize()


def _draw_camera(plant, body, mast_length):
    """The housing (8 × 6 × 6 cm) and the mast (a 2 cm radius cylinder down to the
    chassis), both behind the optical centre, at z_C < 0 (y_C is down)."""
    plant.RegisterVisualGeometry(body, RigidTransform([0.0, 0.0, -0.04]),
                                 Box(0.08, 0.06, 0.06), "housing",
                                 np.array(CAMERA_RGBA))
    plant.RegisterVisualGeometry(
        body, RigidTransform(RotationMatrix.MakeXRotation(math.pi / 2),
                             [0.0, 0.5 * mast_length, -0.04]),
        Cylinder(0.02, mast_length), "mast", np.array(CHASSIS_RGBA))
    plant.Finalize()

