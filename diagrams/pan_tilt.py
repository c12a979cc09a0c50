"""Gaze control on a pan-tilt head (Handbook of Robotics ch. 34, Fig. 34.16): the
head keeps the target plate's image centroid at the image centre while the plate
moves (``target``), with the centroid scheme (``scheme: !Centroid {}`` by default,
s = (x̄, ȳ), k = 2) and a tracking law's feed-forward (``tracking``, 34.8).

rendered head camera (RgbdSensor on ``pan_tilt::camera_optical``) →
FeatureDetector of the plate's disks → scheme → law → JointSpaceMapper → the
kinematic head (``AddPanTiltStation``: q = ∫q̇). The plate moves by
AddTargetMotion (its TargetTrajectorySource and AddMovingTarget; a fixed target
too: its motion is the identity).

``joint_law: direct`` (the default) applies q̇ = −Ĵ_s⁺ (λ e + ∂ê/∂t) with the
2×2 joint-space feature Jacobian Ĵ_s = L̂ ᶜX_N J(q) (34.35, 34.38); ``twist``
maps the law's camera twist v_c = −λ L̂⁺ e − L̂⁺ ∂ê/∂t through J⁺ (34.5, 34.35).

What the runner sees as the target (``image_points``, ``depths``) is the
centroid of the detected disks and their mean depth, with the goal s* = (0, 0):
the trace's ``pixel_error_rms`` (and a tracking run's ``steady_pixel_error_rms``)
is then the centroid's distance to the image centre in pixels, whatever the
scheme. The trace's ``X_CO`` is the true plate pose X_WC(q)⁻¹ X_WO(t).
"""

import dataclasses
import math

import numpy as np
from pydrake.common.schema import Transform
from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Rgba
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import MatrixGain
from pydrake.systems.sensors import CameraConfig

from drake_vs.checks import check_choice, check_range, check_shape, check_transform
from drake_vs.loops import (
    AddDiskCamera,
    AddEyeInHandArm,
    AddServoScheme,
    BuiltLoop,
    ExportLoopOutputs,
    Goal,
    Measurements,
    RunResult,
    ServoSettings,
    check_points_visible,
    depth_limit,
    run_and_write,
    run_built_loop,
    summarize_run,
)
from drake_vs.loops.image_feature_schemes import centroid_features_from_points
from drake_vs.loops.law_configs import Lqg
from drake_vs.loops.robots import AddRealizedMotion, check_joint_law
from drake_vs.loops.scene_checks import (check_fov_y_deg, check_image_size,
                                         check_scheme_views, check_target_points)
from drake_vs.loops.scheme_configs import Centroid, SchemeConfig
from drake_vs.loops.stall import JointLimitStop
from drake_vs.loops.target_motion import AddTargetMotion, AddTrueTargetPose
from drake_vs.scenes.arm import TARGET_POINTS_O
from drake_vs.scenes.arm_station import POSITION_LIMIT_MARGIN
from drake_vs.scenes.pan_tilt import (PAN_TILT_POSITION_LOWER, PAN_TILT_POSITION_UPPER,
                                     AddPanTilt)
from drake_vs.scenes.pan_tilt_station import PAN_TILT_DEFAULT_X_WB, AddPanTiltStation
from drake_vs.scenes.rgbd_camera import CameraModelFromConfig, frame_camera_config
from drake_vs.systems import (CameraPathVisualizer, FeaturesFromVectors,
                              FramePoseFromPositions)

# The laws a head follows: the camera twist through J⁺, or directly in joints.
PAN_TILT_JOINT_LAWS = ("direct", "twist")
CAMERA_PATH_COLOR = Rgba(1.0, 0.0, 1.0, 1.0)
# The plate facing a camera at q = 0 (+Z_O toward the head, +X_O to the image's
# right, +Y_O up), 2 m in front of the camera, a little left of and above its axis.
DEFAULT_X_WO = RigidTransform(RollPitchYaw(np.radians([90.0, 0.0, -90.0])),
                              [2.05, 0.25, 1.35])


@dataclasses.dataclass
class Scenario(ServoSettings):
    """A gaze-control scenario for the pan-tilt head (see diagrams/pan_tilt_*.yaml).

    The servo and tracking fields (``scheme``, ``gain``, ``period``, ``target``,
    ``tracking``, ``duration``, ``steady_window``, ``max_lost_s``, …) are
    ServoSettings'; ``scheme`` defaults to ``!Centroid {}`` (any scheme with an
    L̂ works with ``joint_law: direct``, any at all with ``twist``).
    ``q_initial`` is (q_pan, q_tilt) [rad] at the start, inside the head's limits
    (pan ±170°, tilt −90° … +30°, ``POSITION_LIMIT_MARGIN`` inside); ``X_WO`` the
    plate's pose at t = 0 in the world (the head's base 1 m above the floor at
    the origin, its camera 1.2 m high at q = 0 looking along +x), its four disks
    in front of the camera and in the image at ``q_initial``. ``image_size``
    [px] and ``fov_y_deg`` keep to ``check_image_size`` and ``check_fov_y_deg``.
    ``joint_law``: "direct" (q̇ = −Ĵ_s⁺ (λ e + ∂ê/∂t), Ĵ_s = L̂ ᶜX_N J(q), 2×k)
    or "twist" (q̇ = J⁺ v_c of the law's twist). ``position_limit_time_constant``
    (in (period, 10 s]) is the JointSpaceMapper's approach to a limit, and
    ``joint_limit`` (a JointLimitStop) says when a joint held at its limit ends
    the run ``joint_limit``. The desired view is the plate centred, facing the
    camera at its initial distance (s* its image; the centroid's is (0, 0)).
    """

    diagram: str = "pan_tilt"
    scheme: SchemeConfig = dataclasses.field(default_factory=Centroid)
    gain: float = 2.0
    period: float = 0.05
    max_steps: int = 200
    stop_error: float = 1e-3
    image_size: list[int] = dataclasses.field(default_factory=lambda: [320, 240])
    fov_y_deg: float = 45.0
    q_initial: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0])
    X_WO: Transform = dataclasses.field(default_factory=lambda: Transform(DEFAULT_X_WO))
    joint_law: str = "direct"
    position_limit_time_constant: float = 0.1
    joint_limit: JointLimitStop = dataclasses.field(default_factory=JointLimitStop)


load_scenario = Scenario.Load  # (*, filename=None, data=None) -> Scenario


@dataclasses.dataclass
class Setup:
    """The scenario resolved for the build: validated, poses as RigidTransforms."""

    q_initial: np.ndarray
    X_WO: RigidTransform
    X_CO_initial: RigidTransform
    X_CdO: RigidTransform
    camera_config: CameraConfig
    camera: object  # The PinholeCamera of the rendered camera.


def _camera_config(scenario):
    return frame_camera_config(name="head", image_size=scenario.image_size,
                               fov_y_deg=scenario.fov_y_deg,
                               base_frame="pan_tilt::camera_optical", z_far=6.0)


def _camera_pose(q):
    """X_WC of the head's camera at q (the station's base pose)."""
    plant = MultibodyPlant(0.0)
    head = AddPanTilt(plant, X_WB=PAN_TILT_DEFAULT_X_WB)
    plant.Finalize()
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, head, q)
    return plant.GetFrameByName("camera_optical", head).CalcPoseInWorld(context)


def resolve(scenario):
    """Checks every field once; raises ValueError naming the first bad one."""
    scenario.ValidateServoSettings("pan_tilt")
    scenario.joint_limit.Validate("joint_limit")
    check_choice("joint_law", scenario.joint_law, PAN_TILT_JOINT_LAWS)
    check_joint_law(scenario.joint_law, scenario.scheme, scenario.gain, scenario.law)
    if isinstance(scenario.law, Lqg) and isinstance(scenario.scheme, Centroid):
        raise ValueError("law: !Lqg needs at least 6 features, centroid has 2")
    check_range("position_limit_time_constant", scenario.position_limit_time_constant,
                above=scenario.period, at_most=10.0, unit=" s", why="> the period")
    check_fov_y_deg("fov_y_deg", scenario.fov_y_deg)
    if len(scenario.image_size) != 2:
        raise ValueError(f"image_size: expected [width, height], got {scenario.image_size!r}")
    check_image_size("image_size", *scenario.image_size, sides=("[0]", "[1]"))
    q = check_shape("q_initial", scenario.q_initial, (2,))
    for i, (name, q_i, lower, upper) in enumerate(zip(
            ("pan", "tilt"), q, PAN_TILT_POSITION_LOWER, PAN_TILT_POSITION_UPPER)):
        lower, upper = lower + POSITION_LIMIT_MARGIN, upper - POSITION_LIMIT_MARGIN
        if not lower <= q_i <= upper:
            raise ValueError(
                f"q_initial[{i}]: {name} at {math.degrees(q_i):.4g}° is outside its "
                f"range [{math.degrees(lower):.4g}°, {math.degrees(upper):.4g}°]")
    X_WO = check_transform("X_WO", scenario.X_WO)
    check_target_points("scheme", TARGET_POINTS_O, scenario.scheme)
    config = _camera_config(scenario)
    camera = CameraModelFromConfig(config)
    X_CO = _camera_pose(q).InvertAndCompose(X_WO)
    check_points_visible("X_WO", X_CO.GetAsMatrix4(), TARGET_POINTS_O, camera)
    # The disks are on the plate's front face (+Z_O): it must face the camera.
    if not X_CO.rotation().matrix()[:, 2] @ -X_CO.translation() > 0.0:
        raise ValueError("X_WO: the plate's front face (+Z_O) faces away from the "
                         "camera at q_initial: its disks cannot be seen")
    distance = float(np.linalg.norm(X_CO.translation()))
    X_CdO = RigidTransform(RollPitchYaw(math.pi, 0.0, 0.0), [0.0, 0.0, distance])
    check_scheme_views(scenario.scheme, TARGET_POINTS_O, X_CdO.GetAsMatrix4(),
                       X_CO.GetAsMatrix4())
    return Setup(q, X_WO, X_CO, X_CdO, config, camera)


def _centroid_goal(goal):
    """The goal as the runner sees it: one point, the centroid, at s* = (0, 0)
    (the image centre) with the mean depth."""
    return Goal(p_OP=goal.p_OP.mean(axis=0, keepdims=True), s_star=np.zeros(2),
                Z_star=np.array([goal.Z_star.mean()]), X_CdO=goal.X_CdO,
                s_initial=centroid_features_from_points(
                    goal.s_initial, goal.Z_initial, goal.s_star, goal.Z_star).s,
                Z_initial=np.array([goal.Z_initial.mean()]))


def _add_centroid_point(builder, goal, measurements):
    """Measurements of one point, the centroid of the detected disks (NaN where a
    disk is lost), at their mean depth, with the disks' visibility."""
    n = goal.num_points
    point = builder.AddNamedSystem("centroid_point", FeaturesFromVectors(
        input_sizes=(("features", 2 * n), ("depths", n)),
        feature_function=lambda s, Z: centroid_features_from_points(
            s, Z, goal.s_star, goal.Z_star), num_features=2))
    mean_depth = builder.AddNamedSystem("mean_depth", MatrixGain(np.full((1, n), 1.0 / n)))
    builder.Connect(measurements.features, point.GetInputPort("features"))
    builder.Connect(measurements.depths, point.GetInputPort("depths"))
    builder.Connect(measurements.depths, mean_depth.get_input_port())
    return Measurements(features=point.GetOutputPort("features"),
                        depths=mean_depth.get_output_port(),
                        visibility=measurements.visibility, X_CO=measurements.X_CO)


def build(scenario, *, meshcat=None):
    """Returns the BuiltLoop of ``scenario``.

    The diagram exports ExportLoopOutputs' outputs (``image_points`` and
    ``depths`` the disks' centroid and mean depth, ``X_CO`` the true plate pose)
    and ``q``, ``limited_joint``, ``velocity_command``, ``target_pose``.

    Args:
        scenario: a Scenario.
        meshcat: a ``pydrake.geometry.Meshcat`` to draw the scene and the camera's
            path in, or None.
    """
    setup = resolve(scenario)
    goal = Goal.FromModel(TARGET_POINTS_O, setup.X_CdO, setup.X_CO_initial)
    builder = DiagramBuilder()
    station = AddPanTiltStation(builder, q_initial=setup.q_initial)
    target = AddTargetMotion(builder, target=scenario.target, X_WO_initial=setup.X_WO,
                             scene_graph=station.scene_graph)
    _, _, measurements = AddDiskCamera(
        builder, config=setup.camera_config, camera=setup.camera, plant=station.plant,
        scene_graph=station.scene_graph)
    camera_pose = builder.AddNamedSystem("X_WC", FramePoseFromPositions(
        plant=station.plant, model_instance=station.head,
        frame_A=station.plant.world_frame(), frame_B=station.camera_frame,
        output_name="X_WC"))
    builder.Connect(station.position, camera_pose.get_input_port())
    X_WC = camera_pose.GetOutputPort("X_WC")
    measurements = dataclasses.replace(
        measurements, X_CO=AddTrueTargetPose(builder, X_WC=X_WC, target=target))
    scheme, law = AddServoScheme(
        builder, settings=scenario, goal=goal, measurements=measurements,
        camera=setup.camera, X_WC=X_WC, V_WO=target.V_WO,
        applied_twist=AddRealizedMotion(
            builder, scheme=scenario.scheme, period=scenario.period,
            joint_law=scenario.joint_law, position=station.position, X_WC=X_WC))
    mapper = AddEyeInHandArm(
        builder, station=station, period=scenario.period, scheme=scheme, law=law,
        joint_law=scenario.joint_law, gain=scenario.gain,
        position_limit_time_constant=scenario.position_limit_time_constant,
        near_limit_angle=math.radians(scenario.joint_limit.margin_deg),
        model_instance=station.head)
    ExportLoopOutputs(builder, scheme=scheme, law=law,
                      measurements=_add_centroid_point(builder, goal, measurements),
                      X_CO=measurements.X_CO, X_WC=X_WC,
                      command_scale=mapper.GetOutputPort("command_scale"), extra={
                          "q": station.position,
                          "limited_joint": mapper.GetOutputPort("limited_joint"),
                          "velocity_command": mapper.GetOutputPort("velocity_command"),
                          **({"joint_margins": mapper.GetOutputPort("joint_margins")}
                             if mapper.HasOutputPort("joint_margins") else {}),
                          **target.extra})
    view = None
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, station.scene_graph, meshcat,
                                       MeshcatVisualizerParams(publish_period=scenario.period))
        CameraPathVisualizer.AddToBuilder(
            builder, meshcat, X_WC, setup.camera, period=scenario.period,
            color=CAMERA_PATH_COLOR, tube_radius=0.003, path_redraw_period=0.5)
        centre = 0.5 * (setup.X_WO.translation() + [0.0, 0.0, 1.2])
        view = (centre + [-1.5, 2.0, 1.0], centre)
    diagram = builder.Build()
    diagram.set_name(f"pan_tilt_{scenario.scheme.name}")
    centroid_goal = _centroid_goal(goal)
    return BuiltLoop(
        diagram=diagram, setup=setup, goal=centroid_goal, X_CdO=setup.X_CdO,
        camera=setup.camera,
        depth_limit=depth_limit(scenario, centroid_goal.Z_star, centroid_goal.Z_initial),
        title=f"pan_tilt {scenario.scheme.name} ({scenario.joint_law}, "
              f"{scenario.tracking.name})",
        view=view, joint_limit=scenario.joint_limit)


def simulate(scenario, *, built=None, simulator_hook=None, stop_when_lost=True):
    """Runs the loop period by period (``run_servo_loop``). Returns a RunResult;
    its summary adds the joint law, the tracking law and the final q."""
    run = run_built_loop(built or build(scenario), scenario,
                         simulator_hook=simulator_hook, stop_when_lost=stop_when_lost)
    q = run.trace[["q1", "q2"]]
    q_final = q[-1] if len(q) else np.full(2, np.nan)
    summary = {**summarize_run(run, scenario), "joint_law": scenario.joint_law,
               "tracking": scenario.tracking.name, "target": scenario.target.name,
               "q_final": [float(v) for v in q_final]}
    return RunResult(run.trace, summary)


def run(scenario, out_dir, *, meshcat=False):
    """Simulates ``scenario`` and writes trace.csv, summary.json, plots.png and
    meshcat.html into ``out_dir``; with ``meshcat=True`` the scene is also served
    live while it runs. Returns the summary."""
    return run_and_write(scenario, out_dir, build=build, simulate=simulate, live=meshcat)
