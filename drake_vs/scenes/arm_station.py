"""The Viper 850 work cell in a diagram: arm, floor, target plate and a SceneGraph
that renders, driven by a joint-velocity command (layer 4).

Two ways to turn the command q̇ into motion:

* ``"kinematic"``: q = ∫ q̇ by an ``Integrator``; the plant is not in
  the builder, its geometry follows q through ``MultibodyPositionToGeometryPose``.
  Exact and cheap: the one for tests of the servo laws.
* ``"dynamic"``: a discrete ``MultibodyPlant`` with the arm's own
  joint PD controllers (``PdControllerGains`` on each actuator, torques clipped
  at the URDF effort limits) tracking the desired state [q_d; q̇_d], with
  q_d = ∫ q̇ and q̇_d = q̇. Gravity is switched off for the arm, which is
  perfect gravity compensation (as manipulation's JointStiffnessDriver does).
  The measured q is the plant's, so the servo loop closes through the dynamics.
  That plant has a SceneGraph of its own, for contact only; the rendering
  SceneGraph draws the same model at the plant's q (``MultibodyPositionToGeometryPose``
  again). With one SceneGraph for both, every plant step's contact query pushed
  every geometry's pose into the renderer as well: 54 µs a step, 0.027 s per
  simulated second at the 2 ms step, for frames drawn at 30 Hz.

Either way the station offers the same two ports: ``velocity_command`` (q̇ in)
and ``position`` (the arm's q out), plus the plant for cameras and Jacobians, and
the position limits a command must respect: the URDF's, ``POSITION_LIMIT_MARGIN``
inside. A PD target held at a hard limit presses the joint into the plant's
joint-limit constraint, and the SAP contact solver then fails to converge (seen
with q5 held at its 120° limit); the dynamic station also saturates q_d = ∫ q̇
at these limits, since q_d runs ahead of the measured q that the command's
limits are computed from.

A moving target (``moving_target=True``): the station then adds no plate to
either plant (``plate_frame`` is None) and the caller poses one on the rendering
SceneGraph from a pose port, ``drake_vs.scenes.moving_target.AddMovingTarget(
builder, scene_graph=station.scene_graph, X_WO=...)``. Only the camera sees it;
the dynamic plant's contact does not.

Tool markers (``tool_markers=True``, eye-to-hand): the marker plate of
``drake_vs.scenes.tool_markers`` is welded to ``link6`` in the rendering plant
only, so a fixed camera sees it ride on the flange (``marker_frame`` is its frame
M). The dynamic plant does not have it: its mass model (0.15 kg at the flange)
and its contact are ignored there.
"""

import dataclasses

import numpy as np
from pydrake.geometry import MakeRenderEngineVtk, RenderEngineVtkParams, SceneGraph
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import PdControllerGains
from pydrake.systems.primitives import (
    Demultiplexer,
    Integrator,
    Multiplexer,
    PassThrough,
    Saturation,
)
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from drake_vs.checks import check_choice, check_positive, check_shape
from drake_vs.models import ConfigureParser
from drake_vs.scenes.arm import AddFloor, AddTarget, AddViper850
from drake_vs.scenes.tool_markers import AddToolMarkers

ARM_DYNAMICS = ("kinematic", "dynamic")

# The renderer every drake_vs camera names (RenderEngineVtk, headless).
RENDERER_NAME = "vtk"

# How far [rad] inside the URDF's position limits a command stops (above).
POSITION_LIMIT_MARGIN = 0.01


@dataclasses.dataclass
class PdGains:
    """Joint PD gains of the dynamic arm: τ = kp (q_d − q) + kd (q̇_d − q̇) [N·m/rad,
    N·m·s/rad], one value for every joint or one per joint."""

    kp: list[float] = dataclasses.field(default_factory=lambda: [4000.0] * 6)
    kd: list[float] = dataclasses.field(default_factory=lambda: [250.0] * 6)


@dataclasses.dataclass
class ArmStation:
    """What ``AddArmStation`` put in the builder.

    Attributes:
        plant: the model that ``scene_graph`` draws (finalized, continuous, not
            in the builder): for cameras, Jacobians, inverse kinematics.
        scene_graph: the SceneGraph with the "vtk" renderer.
        arm: the arm's ModelInstanceIndex (in both plants).
        camera_frame: the arm's ``camera_optical`` frame (of ``plant``).
        plate_frame: the target's frame O (``plate``, of ``plant``); None with
            ``moving_target=True`` (no plate in the plants: see the module).
        velocity_command: input port of q̇ (the joint-velocity command).
        position: output port of the arm's q (measured, from the plant, when
            dynamic).
        desired_position: output port of q_d = ∫ q̇ (= position when kinematic;
            saturated at the limits below when dynamic).
        position_lower_limits, position_upper_limits: (6,) the limits a command
            must respect: the plant's, ``POSITION_LIMIT_MARGIN`` inside.
        dynamic_plant: the discrete MultibodyPlant in the builder (dynamic), with
            its own contact-only SceneGraph; None when kinematic.
        marker_frame: the tool markers' frame M (``markers``, of ``plant``) with
            ``tool_markers=True``, else None (see the module).
    """

    plant: MultibodyPlant
    scene_graph: SceneGraph
    arm: object
    camera_frame: object
    plate_frame: object
    velocity_command: object
    position: object
    desired_position: object
    position_lower_limits: np.ndarray
    position_upper_limits: np.ndarray
    dynamic_plant: MultibodyPlant | None = None
    marker_frame: object = None


def _per_joint(name, values, n):
    """(n,) finite values ≥ 0, from one value (for every joint) or n."""
    values = check_shape(name, [values] if np.isscalar(values) else values, (None,))
    if values.size == 1:
        values = np.full(n, values[0])
    if values.shape != (n,) or np.any(values < 0):
        raise ValueError(f"{name}: expected 1 or {n} finite values ≥ 0, got {values}")
    return values


def AddArmStation(builder, *, X_WO, q_initial, dynamics="kinematic",
                  time_step=1e-3, pd_gains=None, moving_target=False,
                  tool_markers=False):
    """Adds the Viper 850, the floor and the target plate at X_WO, and their motion
    from a q̇ command, to ``builder``.

    Args:
        builder: a DiagramBuilder.
        X_WO: RigidTransform of the plate's frame O in the world (the arm's base
            is the world origin); None with ``moving_target``.
        q_initial: (6,) the arm's q at t = 0 [rad].
        dynamics: "kinematic" or "dynamic" (module docstring).
        time_step: the discrete plant's step [s] (dynamic only).
        pd_gains: PdGains (dynamic only; default PdGains()).
        moving_target: True to add no plate (the caller adds ``AddMovingTarget``
            on ``station.scene_graph``; module docstring).
        tool_markers: True to weld the tool markers to ``link6`` in the
            rendering plant (not the dynamic one; module docstring).

    Returns:
        ArmStation.

    Raises:
        ValueError: an unknown ``dynamics``, a q_initial not of 6 finite values,
            a non-positive time_step, bad gains, a ``moving_target`` not a
            bool or with an X_WO other than None, a ``tool_markers`` not a bool.
    """
    dynamic = check_choice("dynamics", dynamics, ARM_DYNAMICS) == "dynamic"
    q_initial = check_shape("q_initial", q_initial, (6,))
    if not isinstance(moving_target, bool):
        raise ValueError(f"moving_target: must be True or False, got {moving_target!r}")
    if moving_target and X_WO is not None:
        raise ValueError("X_WO: must be None with moving_target=True (the plate's pose "
                         "then comes from AddMovingTarget's X_WO port)")
    add_plate = not moving_target
    if not isinstance(tool_markers, bool):
        raise ValueError(f"tool_markers: must be True or False, got {tool_markers!r}")
    if dynamic:
        time_step = check_positive("time_step", time_step)
        gains = pd_gains or PdGains()
        kp, kd = (_per_joint(f"pd_gains.{name}", getattr(gains, name), 6)
                  for name in ("kp", "kd"))

    scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
    scene_graph.AddRenderer(RENDERER_NAME, MakeRenderEngineVtk(RenderEngineVtkParams()))
    plant, arm = _add_work_cell(MultibodyPlant(0.0), scene_graph, X_WO, add_plate,
                                tool_markers)
    plant.Finalize()
    plant.SetDefaultPositions(arm, q_initial)
    # The rendered model follows q; the plant is not in the diagram: the systems
    # built with it (this one, the mapper, the pose readers) keep it alive there.
    to_pose = builder.AddNamedSystem(
        "to_geometry_pose", MultibodyPositionToGeometryPose(plant))
    builder.Connect(to_pose.get_output_port(),
                    scene_graph.get_source_pose_port(plant.get_source_id()))

    q_lower = plant.GetPositionsFromArray(
        arm, plant.GetPositionLowerLimits()) + POSITION_LIMIT_MARGIN
    q_upper = plant.GetPositionsFromArray(
        arm, plant.GetPositionUpperLimits()) - POSITION_LIMIT_MARGIN
    integrator = builder.AddNamedSystem("velocity_integrator", Integrator(q_initial))
    desired_position = integrator.get_output_port()
    dynamic_plant = None
    if dynamic:
        dynamic_plant = _add_dynamic_plant(builder, X_WO, add_plate, q_initial,
                                           time_step, kp, kd)
        saturation = builder.AddNamedSystem("desired_position_limits",
                                            Saturation(q_lower, q_upper))
        builder.Connect(integrator.get_output_port(), saturation.get_input_port())
        desired_position = saturation.get_output_port()
        desired_state = builder.AddNamedSystem("desired_state", Multiplexer([6, 6]))
        builder.Connect(desired_position, desired_state.get_input_port(0))
        builder.Connect(desired_state.get_output_port(),
                        dynamic_plant.get_desired_state_input_port(arm))
        state = builder.AddNamedSystem("measured_state", Demultiplexer([6, 6]))
        builder.Connect(dynamic_plant.get_state_output_port(arm), state.get_input_port())
        velocity_inputs = [integrator.get_input_port(), desired_state.get_input_port(1)]
        position = state.get_output_port(0)
    else:
        velocity_inputs = [integrator.get_input_port()]
        position = integrator.get_output_port()
    builder.Connect(position, to_pose.get_input_port())
    # One input port for q̇ whatever the mode: a pass-through fans it out.
    command = builder.AddNamedSystem("velocity_command", PassThrough(6))
    for port in velocity_inputs:
        builder.Connect(command.get_output_port(), port)
    return ArmStation(
        plant=plant, scene_graph=scene_graph, arm=arm,
        camera_frame=plant.GetFrameByName("camera_optical", arm),
        plate_frame=plant.GetFrameByName("plate") if add_plate else None,
        velocity_command=command.get_input_port(), position=position,
        desired_position=desired_position, position_lower_limits=q_lower,
        position_upper_limits=q_upper, dynamic_plant=dynamic_plant,
        marker_frame=plant.GetFrameByName("markers") if tool_markers else None)


def _add_work_cell(plant, scene_graph, X_WO, add_plate, tool_markers=False):
    """The arm, the floor, (if ``add_plate``) the plate and (if ``tool_markers``)
    the tool markers in ``plant``, registered with ``scene_graph``; returns (plant,
    the arm's model instance)."""
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    parser = ConfigureParser(Parser(plant))
    arm = AddViper850(plant, parser)
    AddFloor(plant, parser)
    if add_plate:
        AddTarget(plant, parser, X_WO=X_WO)
    if tool_markers:
        AddToolMarkers(plant, parser, arm=arm)
    return plant, arm


def _add_dynamic_plant(builder, X_WO, add_plate, q_initial, time_step, kp, kd):
    """The discrete plant with PD-controlled joints (gains kp, kd) and its
    contact-only SceneGraph, in ``builder`` (module docstring). Parsed like the
    rendered model, its arm has the same model instance index."""
    contact_scene_graph = builder.AddNamedSystem("contact_scene_graph", SceneGraph())
    plant, arm = _add_work_cell(MultibodyPlant(time_step), contact_scene_graph, X_WO,
                                add_plate)
    # Not GetJointActuatorIndices(arm): before Finalize that returns [] for a model
    # instance. All the plant's actuators are the arm's six, in joint order.
    for i, index in enumerate(plant.GetJointActuatorIndices()):
        plant.get_mutable_joint_actuator(index).set_controller_gains(
            PdControllerGains(p=kp[i], d=kd[i]))
    plant.set_gravity_enabled(arm, False)
    # Outputs computed from the state rather than sampled at each step: with
    # sampled ports every plant step is an unrestricted update, and one that
    # falls on a camera tick runs before the controller's update there, so the
    # frame would be rendered and detected twice at such ticks.
    plant.SetUseSampledOutputPorts(False)
    plant.Finalize()
    plant.SetDefaultPositions(arm, q_initial)
    builder.AddNamedSystem("plant", plant)
    builder.Connect(plant.get_geometry_pose_output_port(),
                    contact_scene_graph.get_source_pose_port(plant.get_source_id()))
    builder.Connect(contact_scene_graph.get_query_output_port(),
                    plant.get_geometry_query_input_port())
    return plant

