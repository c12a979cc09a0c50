"""The quadrotor (Handbook 34.10): one rigid body in a MultibodyPlant driven by four
Drake ``Propeller``s, over the floor and the target plate, with a SceneGraph that
renders (layer 4).

Model: ``models/quadrotor.sdf`` (body frame B: origin at the centre of mass, +x_B
forward, +y_B left, +z_B up). The mass, the inertia and the rotor positions of
the parsed model are those of ``QuadrotorParams`` (defaults: Drake's
QuadrotorPlant, m = 0.775 kg, L = 0.15 m, I = diag(0.0015, 0.0025, 0.0035)).

Joint: the body hangs on an ``RpyFloatingJoint`` (world → base_link), so the state
is 12: q = [roll, pitch, yaw, x, y, z] (R_WB = Rz(yaw) Ry(pitch) Rx(roll)),
v = [ω_WB_W, v_WB_W] (the angular velocity and the velocity of the centre of mass,
both in world). With Drake's default quaternion floating joint the state is 13,
its linearisation has controllability rank 12, and ``LinearQuadraticRegulator``
raises; the RPY joint's singularity (pitch = ±90°) is far from any flight here.

Rotors: "+" layout as QuadrotorPlant: rotor i at (L, 0), (0, L), (−L, 0), (0, −L)
in B (front, left, back, right). Rotor i pushes kF·u_i along +z_B and twists
the body by ±kM·u_i about +z_B (+ for rotors 0 and 2, − for 1 and 3), so a
positive yaw moment is u_0 + u_2 − u_1 − u_3 > 0. With kF = 1 the command u_i
is the rotor's thrust in newtons.

Command path: ``rotor_command`` (4) → ``Saturation`` to [0, max_thrust] (a rotor
cannot pull) → an optional ``FirstOrderLowPassFilter`` (the motor's time
constant; 0 = none) → ``Propeller`` → the plant's applied spatial forces. The
filter comes after the clip, so the applied thrust stays in [0, max_thrust].

The plant is continuous by default (``time_step=0.0``): without contact the body
dynamics are smooth and an error-controlled integrator takes long steps.
"""

import dataclasses
import pathlib
import xml.etree.ElementTree as ElementTree

import numpy as np
from pydrake.geometry import MakeRenderEngineVtk, RenderEngineVtkParams, SceneGraph
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant, Propeller, PropellerInfo
from pydrake.multibody.tree import FixedOffsetFrame, RpyFloatingJoint
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import FirstOrderLowPassFilter, Saturation

from drake_vs.checks import check_finite, check_non_negative, check_positive
from drake_vs.models import ConfigureParser, package_xml
from drake_vs.scenes.arm import AddFloor, AddTarget
from drake_vs.scenes.arm_station import RENDERER_NAME

__all__ = [
    "GRAVITY",
    "QUADROTOR_URL",
    "AddQuadrotor",
    "MakeQuadrotorDynamics",
    "Quadrotor",
    "QuadrotorParams",
    "hover_thrust",
    "rotor_layout",
]

QUADROTOR_URL = "package://drake_vs/quadrotor.sdf"

# Drake's default gravity [m/s²] (MultibodyPlant's UniformGravityFieldElement).
GRAVITY = 9.81

# The rotor positions in B for an arm length of 1 ("+" layout) and the sign of
# each rotor's reaction moment about +z_B.
_ROTOR_DIRECTIONS = ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))
_ROTOR_MOMENT_SIGNS = (1.0, -1.0, 1.0, -1.0)


@dataclasses.dataclass
class QuadrotorParams:
    """Physical parameters of the quadrotor (defaults: Drake's QuadrotorPlant).

    Attributes:
        mass: [kg].
        arm_length: centre of mass to each rotor axis [m].
        inertia: (Ixx, Iyy, Izz) about the centre of mass, in B [kg·m²].
        kF: thrust per unit rotor command [N per unit]; with 1 the command is N.
        kM: reaction moment per unit rotor command [N·m per unit].
        max_thrust: the largest command of one rotor (the command is clipped to
            [0, max_thrust]); default 2.5 × the hover command m g / 4 (for kF = 1).
        motor_time_constant: first-order lag of each rotor [s]; 0 = none.
    """

    mass: float = 0.775
    arm_length: float = 0.15
    inertia: list[float] = dataclasses.field(
        default_factory=lambda: [0.0015, 0.0025, 0.0035])
    kF: float = 1.0
    kM: float = 0.0245
    max_thrust: float = 2.5 * 0.775 * GRAVITY / 4
    motor_time_constant: float = 0.0

    def Validate(self, prefix="quadrotor"):
        """Raises a one-line ValueError naming the first bad field."""
        check_positive(f"{prefix}.mass", self.mass)
        check_positive(f"{prefix}.arm_length", self.arm_length)
        inertia = np.asarray(self.inertia, dtype=float) if _is_numbers(
            self.inertia) else None
        if inertia is None or inertia.shape != (3,) or not np.all(
                np.isfinite(inertia)) or np.any(inertia <= 0):
            raise ValueError(f"{prefix}.inertia: must be 3 positive, finite values "
                             f"(Ixx, Iyy, Izz), got {self.inertia!r}")
        ixx, iyy, izz = inertia
        if ixx + iyy < izz or iyy + izz < ixx or izz + ixx < iyy:
            raise ValueError(f"{prefix}.inertia: {list(inertia)} breaks the triangle "
                             "inequality (no rigid body has it)")
        check_positive(f"{prefix}.kF", self.kF)
        check_finite(f"{prefix}.kM", self.kM)
        check_positive(f"{prefix}.max_thrust", self.max_thrust)
        hover = hover_thrust(self)
        if self.max_thrust <= hover:
            raise ValueError(
                f"{prefix}.max_thrust: {self.max_thrust:g} cannot hover: four rotors "
                f"need more than m g / (4 kF) = {hover:g} each")
        check_non_negative(f"{prefix}.motor_time_constant", self.motor_time_constant)


def _is_numbers(value):
    try:
        np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return False
    return True


def hover_thrust(params):
    """The rotor command that holds the vehicle still: m g / (4 kF)."""
    return params.mass * GRAVITY / (4.0 * params.kF)


def rotor_layout(params):
    """The four rotors' ``PropellerInfo`` positions in B, a (4, 3) array ("+")."""
    L = params.arm_length
    return np.array([[L * cx, L * cy, 0.0] for cx, cy in _ROTOR_DIRECTIONS])


@dataclasses.dataclass
class Quadrotor:
    """What ``AddQuadrotor`` returns.

    Attributes:
        plant: the MultibodyPlant (named "plant"), 12 states (see the module doc).
        scene_graph: the SceneGraph (named "scene_graph") with the "vtk" renderer.
        instance: the quadrotor's ModelInstanceIndex.
        body: its RigidBody ``base_link``.
        camera_frame: ``quadrotor::camera_optical`` (looking down, tilted).
        rotor_command: the input port of the four rotor commands (clipped to
            [0, max_thrust]).
        applied_thrust: the output port of the thrust commands that reach the
            propellers (after the clip and the lag).
        state: the plant's state output of the quadrotor (12).
        body_poses: the plant's body poses output (abstract).
        params: the QuadrotorParams used.
        X_WB_initial: the body's initial pose (the plant's default).
        plate_frame: the target plate's frame O, or None.
    """

    plant: object
    scene_graph: object
    instance: object
    body: object
    camera_frame: object
    rotor_command: object
    applied_thrust: object
    state: object
    body_poses: object
    params: QuadrotorParams
    X_WB_initial: RigidTransform
    plate_frame: object = None


def _model_text(params):
    """The SDF of ``models/quadrotor.sdf`` with the mass, inertia and rotor
    positions of ``params``."""
    path = pathlib.Path(package_xml()).with_name("quadrotor.sdf")
    tree = ElementTree.parse(path)
    link = tree.getroot().find("model/link[@name='base_link']")
    inertial = link.find("inertial")
    inertial.find("mass").text = repr(float(params.mass))
    for name, value in zip(("ixx", "iyy", "izz"), params.inertia):
        inertial.find(f"inertia/{name}").text = repr(float(value))
    for i, (x, y, _) in enumerate(rotor_layout(params)):
        pose = link.find(f"visual[@name='rotor_{i}']/pose")
        z = pose.text.split()[2]
        pose.text = f"{float(x)!r} {float(y)!r} {z} 0 0 0"
    return ElementTree.tostring(tree.getroot(), encoding="unicode")


def _add_vehicle(plant, parser, params, camera_tilt):
    """Parses the quadrotor into ``plant`` on an RpyFloatingJoint and adds the
    tilted ``camera_optical`` frame; returns (instance, body)."""
    (instance,) = parser.AddModelsFromString(_model_text(params), "sdf")
    body = plant.GetBodyByName("base_link", instance)
    plant.AddJoint(RpyFloatingJoint("quadrotor_rpy", plant.world_frame(),
                                    body.body_frame()))
    mount = plant.GetFrameByName("camera_mount", instance)
    plant.AddFrame(FixedOffsetFrame(
        "camera_optical", mount,
        RigidTransform(RotationMatrix.MakeXRotation(camera_tilt), np.zeros(3)),
        instance))
    return instance, body


def _propellers(params, body):
    return Propeller([
        PropellerInfo(body.index(), RigidTransform(p), params.kF, sign * params.kM)
        for p, sign in zip(rotor_layout(params), _ROTOR_MOMENT_SIGNS)])


def _set_initial_pose(plant, instance, X_WB):
    joint = plant.GetJointByName("quadrotor_rpy", instance)
    joint.set_default_positions(np.concatenate(
        [RollPitchYaw(X_WB.rotation()).vector(), X_WB.translation()]))


def AddQuadrotor(builder, *, params=None, X_WB_initial=None, scene_graph=None,
                 time_step=0.0, X_WO=None, camera_tilt=0.0, floor=True):
    """Adds the quadrotor, the floor and the target plate to ``builder``.

    Args:
        builder: a DiagramBuilder.
        params: QuadrotorParams (default: QuadrotorPlant's); validated here.
        X_WB_initial: the body's pose at t = 0 (default 1.5 m above the world
            origin, level); it becomes the plant's default state (zero velocity).
        scene_graph: a SceneGraph already in ``builder`` (the "vtk" renderer is
            added if it has none); default a new one named "scene_graph".
        time_step: the plant's step [s]; 0 = continuous.
        X_WO: pose of the target plate's frame O (front face z = 0, +Z_O toward
            the viewer), welded to the world; default on the floor at the origin,
            face up (z = 0.005 above the floor top so it renders on top of it);
            ``False`` for no plate.
        camera_tilt: the tilt of ``camera_optical`` from straight down toward
            the front (a rotation about X_C of ``camera_mount``) [rad].
        floor: whether to add the floor (its top face is the world's z = 0).

    Returns:
        Quadrotor.

    Raises:
        ValueError: bad params (naming the field) or a non-finite tilt.
    """
    params = QuadrotorParams() if params is None else params
    params.Validate()
    camera_tilt = check_finite("camera_tilt", camera_tilt)
    X_WB_initial = (RigidTransform([0.0, 0.0, 1.5]) if X_WB_initial is None
                    else RigidTransform(X_WB_initial))
    if scene_graph is None:
        scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
    if not scene_graph.HasRenderer(RENDERER_NAME):
        scene_graph.AddRenderer(RENDERER_NAME,
                                MakeRenderEngineVtk(RenderEngineVtkParams()))
    plant = builder.AddNamedSystem("plant", MultibodyPlant(time_step))
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    builder.Connect(plant.get_geometry_pose_output_port(),
                    scene_graph.get_source_pose_port(plant.get_source_id()))
    builder.Connect(scene_graph.get_query_output_port(),
                    plant.get_geometry_query_input_port())
    parser = ConfigureParser(Parser(plant))
    instance, body = _add_vehicle(plant, parser, params, camera_tilt)
    if floor:
        AddFloor(plant, parser)
    if X_WO is None:
        X_WO = RigidTransform([0.0, 0.0, 0.005])
    if X_WO is not False:
        AddTarget(plant, parser, X_WO=X_WO)
    plant.Finalize()
    _set_initial_pose(plant, instance, X_WB_initial)

    propellers = builder.AddNamedSystem("quadrotor_propellers", _propellers(params, body))
    builder.Connect(plant.get_body_poses_output_port(),
                    propellers.get_body_poses_input_port())
    builder.Connect(propellers.get_output_port(),
                    plant.get_applied_spatial_force_input_port())
    clip = builder.AddNamedSystem(
        "quadrotor_thrust_limits",
        Saturation(np.zeros(4), np.full(4, float(params.max_thrust))))
    applied = clip.get_output_port()
    if params.motor_time_constant > 0:
        lag = builder.AddNamedSystem(
            "quadrotor_motor_lag",
            FirstOrderLowPassFilter(params.motor_time_constant, 4))
        builder.Connect(applied, lag.get_input_port())
        applied = lag.get_output_port()
    builder.Connect(applied, propellers.get_command_input_port())
    return Quadrotor(
        plant=plant, scene_graph=scene_graph, instance=instance, body=body,
        camera_frame=plant.GetFrameByName("camera_optical", instance),
        rotor_command=clip.get_input_port(), applied_thrust=applied,
        state=plant.get_state_output_port(instance),
        body_poses=plant.get_body_poses_output_port(), params=params,
        X_WB_initial=X_WB_initial,
        plate_frame=(plant.GetFrameByName("plate") if X_WO is not False else None))


def MakeQuadrotorDynamics(params=None):
    """The camera-free, geometry-free dynamics: plant + propellers as a Diagram
    with input "u" (the four thrust commands, unclipped, no lag) and output
    "state" (12, as the full scene's). AutoDiff-convertible, so it is what
    ``LinearQuadraticRegulator`` linearises.

    Returns:
        (diagram, plant).
    """
    params = QuadrotorParams() if params is None else params
    params.Validate()
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("plant", MultibodyPlant(0.0))
    parser = ConfigureParser(Parser(plant))
    instance, body = _add_vehicle(plant, parser, params, 0.0)
    plant.Finalize()
    propellers = builder.AddNamedSystem("propellers", _propellers(params, body))
    builder.Connect(plant.get_body_poses_output_port(),
                    propellers.get_body_poses_input_port())
    builder.Connect(propellers.get_output_port(),
                    plant.get_applied_spatial_force_input_port())
    builder.ExportInput(propellers.get_command_input_port(), "u")
    builder.ExportOutput(plant.get_state_output_port(instance), "state")
    diagram = builder.Build()
    diagram.set_name("quadrotor_dynamics")
    return diagram, plant

