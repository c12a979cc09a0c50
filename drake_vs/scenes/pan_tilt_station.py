"""The pan-tilt head in a diagram: the head, the floor and a SceneGraph that
renders, driven by a joint-velocity command, kinematically (layer 4).

q = ∫ q̇ by an ``Integrator``; the plant is not in the builder, its geometry
follows q through ``MultibodyPositionToGeometryPose`` (as the kinematic mode of
``AddArmStation``). Exact and cheap: a gaze-control loop (Handbook ch. 34,
Fig. 34.16) closes through ``velocity_command`` and ``position``, with
J_s = L_s ᶜX_N J(q) (34.35) from the plant's camera Jacobian (e.g.
``JointSpaceMapper(plant=station.plant, camera_frame=station.camera_frame,
model_instance=station.head)``).

The moving target is not part of the station: add it to the same
``scene_graph`` (``drake_vs.scenes.moving_target.AddMovingTarget``: a free body of
a plant of its own, posed from a port, so that no body joins the head's plant).
For tests and a
fixed-target run, ``X_WO`` welds the static target plate into the station's plant.
"""

import dataclasses

import numpy as np
from pydrake.geometry import MakeRenderEngineVtk, RenderEngineVtkParams, SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.primitives import Integrator, PassThrough
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from drake_vs.checks import check_shape
from drake_vs.models import ConfigureParser
from drake_vs.scenes.arm import AddFloor, AddTarget
from drake_vs.scenes.arm_station import POSITION_LIMIT_MARGIN, RENDERER_NAME
from drake_vs.scenes.pan_tilt import AddPanTilt

__all__ = ["AddPanTiltStation", "PAN_TILT_DEFAULT_X_WB", "PanTiltStation"]

# The head's base 1 m above the floor: the camera is then 1.2 m high at q = 0.
PAN_TILT_DEFAULT_X_WB = RigidTransform([0.0, 0.0, 1.0])


@dataclasses.dataclass
class PanTiltStation:
    """What ``AddPanTiltStation`` put in the builder.

    Attributes:
        plant: the model that ``scene_graph`` draws (finalized, continuous, not
            in the builder): for cameras (``X_PB.base_frame`` =
            ``"pan_tilt::camera_optical"``, with ``plant=`` given explicitly),
            Jacobians, poses.
        scene_graph: the SceneGraph with the "vtk" renderer.
        head: the head's ModelInstanceIndex.
        camera_frame: the head's ``camera_optical`` frame (of ``plant``).
        velocity_command: input port of q̇ = (q̇_pan, q̇_tilt) [rad/s].
        position: output port of q = ∫ q̇ (pan, tilt) [rad].
        desired_position: the same port as ``position`` (kinematic).
        position_lower_limits, position_upper_limits: (2,) the limits a command
            must respect: the URDF's, ``POSITION_LIMIT_MARGIN`` inside.
        velocity_limits: (2,) the URDF's |q̇| limits [rad/s] (from the plant).
        plate_frame: the static target's frame O (``plate``) when ``X_WO`` was
            given, else None.
    """

    plant: MultibodyPlant
    scene_graph: SceneGraph
    head: object
    camera_frame: object
    velocity_command: object
    position: object
    desired_position: object
    position_lower_limits: np.ndarray
    position_upper_limits: np.ndarray
    velocity_limits: np.ndarray
    plate_frame: object | None = None


def AddPanTiltStation(builder, *, q_initial, X_WB=None, scene_graph=None, X_WO=None):
    """Adds the pan-tilt head on its base at X_WB, the floor (and, with ``X_WO``, the
    static target plate), and their motion from a q̇ command, to ``builder``.

    Systems added: ``scene_graph`` (when none is given),
    ``pan_tilt_to_geometry_pose``, ``pan_tilt_velocity_integrator`` and
    ``pan_tilt_velocity_command`` (a PassThrough(2)). The command is not limited
    here: a law keeps q̇ within ``velocity_limits`` and q within the position
    limits (e.g. a ``JointSpaceMapper`` given them).

    Args:
        builder: a DiagramBuilder.
        q_initial: (2,) (q_pan, q_tilt) at t = 0 [rad], inside the position limits.
        X_WB: RigidTransform of the head's ``base_link`` in the world (default
            ``PAN_TILT_DEFAULT_X_WB``, 1 m above the floor's top face z = 0).
        scene_graph: a SceneGraph already in ``builder`` to register with (the
            "vtk" renderer is added to it if it has none); default a new one,
            named "scene_graph".
        X_WO: RigidTransform of the static target plate's frame O in the world
            (front face z = 0, +Z_O toward the viewer), or None for no plate.

    Returns:
        PanTiltStation.

    Raises:
        ValueError: a q_initial not of 2 finite values inside the position limits.
    """
    q_initial = check_shape("q_initial", q_initial, (2,))
    X_WB = PAN_TILT_DEFAULT_X_WB if X_WB is None else RigidTransform(X_WB)
    if scene_graph is None:
        scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
    if not scene_graph.HasRenderer(RENDERER_NAME):
        scene_graph.AddRenderer(RENDERER_NAME,
                                MakeRenderEngineVtk(RenderEngineVtkParams()))

    plant = MultibodyPlant(0.0)
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    parser = ConfigureParser(Parser(plant))
    head = AddPanTilt(plant, parser, X_WB=X_WB)
    AddFloor(plant, parser)
    plate_frame = None
    if X_WO is not None:
        AddTarget(plant, parser, X_WO=X_WO)
    plant.Finalize()
    if X_WO is not None:
        plate_frame = plant.GetFrameByName("plate")

    q_lower = plant.GetPositionsFromArray(
        head, plant.GetPositionLowerLimits()) + POSITION_LIMIT_MARGIN
    q_upper = plant.GetPositionsFromArray(
        head, plant.GetPositionUpperLimits()) - POSITION_LIMIT_MARGIN
    if np.any(q_initial < q_lower) or np.any(q_initial > q_upper):
        raise ValueError(
            f"q_initial: {q_initial} is outside the head's position limits "
            f"[{q_lower}, {q_upper}] (the URDF's, {POSITION_LIMIT_MARGIN} rad inside)")
    velocity_limits = plant.GetVelocitiesFromArray(head, plant.GetVelocityUpperLimits())
    plant.SetDefaultPositions(head, q_initial)

    # The rendered model follows q; the plant is not in the diagram: the systems
    # built with it (this one, a mapper, the cameras' pose readers) keep it alive.
    to_pose = builder.AddNamedSystem(
        "pan_tilt_to_geometry_pose", MultibodyPositionToGeometryPose(plant))
    builder.Connect(to_pose.get_output_port(),
                    scene_graph.get_source_pose_port(plant.get_source_id()))
    integrator = builder.AddNamedSystem("pan_tilt_velocity_integrator",
                                        Integrator(q_initial))
    position = integrator.get_output_port()
    builder.Connect(position, to_pose.get_input_port())
    command = builder.AddNamedSystem("pan_tilt_velocity_command", PassThrough(2))
    builder.Connect(command.get_output_port(), integrator.get_input_port())
    return PanTiltStation(
        plant=plant, scene_graph=scene_graph, head=head,
        camera_frame=plant.GetFrameByName("camera_optical", head),
        velocity_command=command.get_input_port(), position=position,
        desired_position=position, position_lower_limits=q_lower,
        position_upper_limits=q_upper, velocity_limits=velocity_limits,
        plate_frame=plate_frame)
