"""Rendered geometry that moves with a pose port: the target plate that the camera
sees move, and a box that occludes it (layer 4).

Neither adds a body to a dynamic plant. Each is a small MultibodyPlant of its own
(continuous, not in the builder) holding one FREE body, registered with the
station's SceneGraph under its own source name; a ``FreeBodyPositions`` turns the
pose port into that plant's q and ``MultibodyPositionToGeometryPose`` turns q into
the body's geometry poses on the SceneGraph's source pose port:

    X_WO ──▶ FreeBodyPositions ──q──▶ MultibodyPositionToGeometryPose ──▶ SceneGraph

The plate is parsed from ``models/target_plate.sdf`` itself (its link ``plate`` is
not static), so it has exactly the welded plate's shapes, colours and roles
(illustration and perception for the visuals, proximity for the box), and the
FeatureDetector finds its disks as it does the welded plate's. The pose port is
the pose of the plate's frame O (= the link's frame) in the world.
"""

import dataclasses

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Box, SceneGraph
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.framework import DiagramBuilder, OutputPort, PortDataType
from pydrake.systems.primitives import ConstantValueSource
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from drake_vs.checks import check_shape
from drake_vs.models import ConfigureParser
from drake_vs.scenes.arm import TARGET_PLATE_URL
from drake_vs.systems.free_body_positions import FreeBodyPositions

__all__ = ["AddMovingTarget", "AddOccluder", "AddStaticOccluder", "ConnectPosedBody",
           "MovingBody", "OCCLUDER_RGBA", "check_pose_port", "partial_occluder_box"]

# The occluder's colour: dark grey, unsaturated, so no disk colour matches it.
OCCLUDER_RGBA = (0.15, 0.15, 0.15, 1.0)


@dataclasses.dataclass
class MovingBody:
    """What ``AddMovingTarget`` / ``AddOccluder`` put in the builder.

    Attributes:
        plant: the body's own MultibodyPlant (finalized, continuous, not in the
            builder; named ``{name}_plant``, which is also its SceneGraph source
            name).
        body: its free body (``plate`` for the target, ``{name}`` for an occluder).
        frame: the body's frame: the plate's frame O, or the box's centre frame B.
        pose: the output port that poses it (the ``X_WO`` / ``X_WB`` given).
        position: the output port of the plant's q ([qw, qx, qy, qz, x, y, z]).
    """

    plant: MultibodyPlant
    body: object
    frame: object
    pose: OutputPort
    position: OutputPort


def AddMovingTarget(builder, *, scene_graph, X_WO, name="moving_target"):
    """Adds the target plate, posed at each evaluation from the port ``X_WO``,
    to the geometry of ``scene_graph`` (module docstring).

    Use it with ``AddArmStation(..., moving_target=True)`` (which then adds no
    plate) on ``station.scene_graph``, or on any SceneGraph with a renderer. The
    plate moves in the rendered images and nowhere else: no plant's dynamics or
    contact sees it. Its pose in a camera C is X_CO = X_WC⁻¹ · X_WO.

    Args:
        builder: the DiagramBuilder that holds ``scene_graph`` and ``X_WO``'s system.
        scene_graph: a SceneGraph in ``builder``.
        X_WO: an output port with a RigidTransform value (abstract), the pose of
            the plate's frame O in the world, e.g. a TargetTrajectorySource's.
        name: names the systems added (``{name}_positions``,
            ``{name}_geometry_pose``) and the plant (``{name}_plant``); unique in
            the builder.

    Returns:
        MovingBody (``frame`` = the plate's frame O).

    Raises:
        ValueError: a builder, scene graph or port of the wrong kind, a port that
            does not carry a RigidTransform, an empty or already used ``name``.
    """
    _check_arguments("AddMovingTarget", builder, scene_graph, "X_WO", X_WO, name)
    plant = _new_plant(name, scene_graph)
    (instance,) = ConfigureParser(Parser(plant)).AddModels(url=TARGET_PLATE_URL)
    body = plant.GetBodyByName("plate", instance)
    plant.Finalize()
    return ConnectPosedBody(builder, scene_graph, plant, body, X_WO, name)


def AddOccluder(builder, *, scene_graph, X_WB, size, name="occluder"):
    """Adds a dark box of ``size``, its centre frame B posed at each evaluation
    from the port ``X_WB``, to the geometry of ``scene_graph``: an obstacle that
    hides part of a target from a camera (illustration and perception roles; no
    proximity role, no dynamics). It is a free body of its own plant, as the
    moving target is (module docstring).

    Args:
        builder: the DiagramBuilder that holds ``scene_graph`` and ``X_WB``'s system.
        scene_graph: a SceneGraph in ``builder``.
        X_WB: an output port with a RigidTransform value (abstract), the box's
            centre frame B in the world (e.g. a TargetTrajectorySource's ``X_WO``,
            or a ConstantValueSource of a RigidTransform).
        size: (3,) the box's sides along B's x, y, z [m], each > 0.
        name: names the systems, the plant (``{name}_plant``) and the body;
            unique in the builder.

    Returns:
        MovingBody (``frame`` = B).

    Raises:
        ValueError: as AddMovingTarget, or a ``size`` not of 3 positive sides.
    """
    _check_arguments("AddOccluder", builder, scene_graph, "X_WB", X_WB, name)
    size = check_shape("AddOccluder size", size, (3,))
    if not np.all(size > 0.0):
        raise ValueError(f"AddOccluder size: each side must be > 0 m, got "
                         f"{size.tolist()}")
    plant = _new_plant(name, scene_graph)
    # Mass and inertia are never used (no dynamics); any valid ones will do.
    body = plant.AddRigidBody(name, SpatialInertia(
        1.0, np.zeros(3), UnitInertia.SolidBox(*size)))
    plant.RegisterVisualGeometry(body, RigidTransform(), Box(*size), f"{name}_visual",
                                 np.array(OCCLUDER_RGBA))
    plant.Finalize()
    return ConnectPosedBody(builder, scene_graph, plant, body, X_WB, name)


def _check_arguments(caller, builder, scene_graph, port_name, port, name):
    if not isinstance(builder, DiagramBuilder):
        raise ValueError(f"{caller} builder: must be a DiagramBuilder, got {builder!r}")
    if not isinstance(scene_graph, SceneGraph):
        raise ValueError(f"{caller} scene_graph: must be a SceneGraph, got "
                         f"{scene_graph!r}")
    check_pose_port(caller, port_name, port)
    if not isinstance(name, str) or not name:
        raise ValueError(f"{caller} name: must be a non-empty string, got {name!r}")
    for suffix in ("_positions", "_geometry_pose"):
        if builder.HasSubsystemNamed(name + suffix):
            raise ValueError(f"{caller} name: {name!r} is already used in the builder "
                             f"(it has a system {name + suffix!r})")


def _new_plant(name, scene_graph):
    """An empty continuous plant named ``{name}_plant``, registered with
    ``scene_graph`` (the plant's name is its source name there)."""
    plant = MultibodyPlant(0.0)
    plant.set_name(f"{name}_plant")
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    return plant


def ConnectPosedBody(builder, scene_graph, plant, body, pose, name):
    """Poses the free ``body`` of ``plant`` (a plant of its own registered with
    ``scene_graph``, not in the builder) from the RigidTransform port ``pose``:
    FreeBodyPositions → MultibodyPositionToGeometryPose → the scene graph's source
    pose port. Returns the MovingBody."""
    positions = builder.AddNamedSystem(f"{name}_positions",
                                       FreeBodyPositions(plant=plant, body=body))
    to_pose = builder.AddNamedSystem(f"{name}_geometry_pose",
                                     MultibodyPositionToGeometryPose(plant))
    builder.Connect(pose, positions.GetInputPort("X_WB"))
    builder.Connect(positions.GetOutputPort("position"), to_pose.get_input_port())
    builder.Connect(to_pose.get_output_port(),
                    scene_graph.get_source_pose_port(plant.get_source_id()))
    return MovingBody(plant=plant, body=body, frame=body.body_frame(), pose=pose,
                      position=positions.GetOutputPort("position"))


def check_pose_port(caller, port_name, port):
    """``port`` is an output port carrying a RigidTransform; a ValueError naming
    ``caller`` and ``port_name`` otherwise."""
    if not isinstance(port, OutputPort):
        raise ValueError(f"{caller} {port_name}: must be an output port, got {port!r}")
    if port.get_data_type() != PortDataType.kAbstractValued or not isinstance(
            port.Allocate().get_value(), RigidTransform):
        raise ValueError(f"{caller} {port_name}: the port "
                         f"{port.get_system().get_name()}.{port.get_name()} must carry "
                         f"a RigidTransform (an abstract-valued port)")


def AddStaticOccluder(builder, *, scene_graph, X_WB, size, name="occluder"):
    """AddOccluder at the fixed pose ``X_WB`` (a RigidTransform), from a
    ConstantValueSource named ``{name}_pose``. Returns the MovingBody."""
    source = builder.AddNamedSystem(f"{name}_pose", ConstantValueSource(
        AbstractValue.Make(RigidTransform(X_WB))))
    return AddOccluder(builder, scene_graph=scene_graph, X_WB=source.get_output_port(),
                       size=size, name=name)


def _segment_area(radius, offset):
    """The area of the part of a disk of ``radius`` beyond a chord ``offset``
    from its centre (in [−radius, radius])."""
    return radius**2 * np.arccos(offset / radius) - offset * np.sqrt(radius**2 - offset**2)


def partial_occluder_box(*, p_OD, radius, fraction, p_OC, standoff, thickness=0.002):
    """A thin box parallel to the plate, ``standoff`` [m] in front of it (toward
    +Z_O), that hides ``fraction`` of the disk centred on ``p_OD`` (in the plate's
    face, z = 0 of O) from a camera centred on ``p_OC``: the disk's part beyond
    a chord, on its outer side (away from O's origin), so the rest of the target
    stays in view.

    The chord's offset d from the disk's centre makes the segment's area
    r² acos(d/r) − d √(r² − d²) equal to fraction · π r² (bisection: the area
    falls as d grows). The camera's rays through the chord meet the plane
    z = standoff on the chord scaled by s = 1 − standoff / z_C about the camera
    (a homothety), so the box's inner edge lies there and the box covers the
    segment's shadow with margin on its other three sides.

    Returns:
        (X_OB, size): the box's centre frame in O (x outward, z = +Z_O) and its
        sides [m].
    """
    p_OD, p_OC = np.asarray(p_OD, dtype=float), np.asarray(p_OC, dtype=float)
    if not 0.0 < fraction < 1.0:
        raise ValueError(f"partial_occluder_box fraction: must be in (0, 1), got "
                         f"{fraction!r}")
    if not p_OC[2] > standoff + thickness:
        raise ValueError(f"partial_occluder_box p_OC: the camera (z = {p_OC[2]:g} m) "
                         f"must be in front of the box (z = {standoff:g} m)")
    outward = np.array([p_OD[0], p_OD[1], 0.0])
    outward = (outward / np.linalg.norm(outward) if np.linalg.norm(outward) > 1e-9
               else np.array([1.0, 0.0, 0.0]))
    lo, hi = -radius, radius
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = ((mid, hi) if _segment_area(radius, mid) > fraction * np.pi * radius**2
                  else (lo, mid))
    p_chord = p_OD + 0.5 * (lo + hi) * outward
    scale = 1.0 - standoff / p_OC[2]
    p_edge = p_chord + (p_OC - p_chord) * standoff / p_OC[2]
    width = scale * 2.0 * radius + radius  # Beyond the segment's far side.
    length = scale * 2.0 * radius + 2.0 * radius
    along = np.cross([0.0, 0.0, 1.0], outward)
    X_OB = RigidTransform(RotationMatrix(np.column_stack([outward, along, [0, 0, 1.0]])),
                          p_edge + 0.5 * width * outward)
    return X_OB, np.array([width, length, thickness])
