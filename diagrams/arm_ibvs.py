"""Eye-in-hand visual servoing on the Viper 850: the arm servoes its rendered wrist
camera to the image it was shown, with any scheme (``scheme: !IbvsPoints {...}``
by default; ``!PbvsCto {}`` with the pose by PnP, ``!Hybrid25dHomography {}``, …).

rendered wrist camera (RgbdSensor on ``link6`` at ``camera_optical``) →
FeatureDetector → scheme → law → JointSpaceMapper (camera twist, q → q̇) → the arm
station (``AddArmStation``: kinematic ∫q̇, or the dynamic plant tracking ∫q̇ with
its joint PD controllers).

The desired features are taught by showing (34.7) by default: the arm is placed
(inverse kinematics) where the camera sees the target at ``X_CO_desired``, the
scene is rendered once and the disks detected (``drake_vs.loops.teach``).
``desired_features: model`` projects the target model instead.
"""

import dataclasses
import math

import numpy as np
from pydrake.common.schema import Transform
from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Rgba
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.sensors import CameraConfig

from drake_vs.checks import check_choice, check_transform
from drake_vs.loops import (
    AddDiskCamera,
    AddEyeInHandArm,
    AddServoScheme,
    BuiltLoop,
    ExportLoopOutputs,
    RunResult,
    check_points_visible,
    depth_limit,
    run_and_write,
    run_built_loop,
    summarize_run,
)
from drake_vs.loops.arm_settings import ArmSettings
from drake_vs.loops.calibration import law_camera_mount
from drake_vs.loops.extrinsic_configs import Extrinsics
from drake_vs.loops.fault_configs import ArmFaults
from drake_vs.loops.faults import AddArmFaults, fault_summary
from drake_vs.loops.probe import RenderedProbe
from drake_vs.loops.robots import AddRealizedMotion
from drake_vs.loops.scene_checks import check_scheme_views
from drake_vs.loops.target_configs import Fixed, Occlusion
from drake_vs.loops.target_motion import AddTargetMotion, AddTrueTargetPose, final_X_CO
from drake_vs.loops.teach import DESIRED_FEATURE_SOURCES, TaughtGoal, teach_arm_goal
from drake_vs.scenes.arm import TARGET_DISK_RADIUS, TARGET_POINTS_O
from drake_vs.scenes.arm_reach import check_arm_target_path
from drake_vs.scenes.arm_station import AddArmStation
from drake_vs.scenes.rgbd_camera import CameraModelFromConfig, frame_camera_config
from drake_vs.spatial import pose_error
from drake_vs.systems import CameraPathVisualizer

CAMERA_PATH_COLOR = Rgba(1.0, 0.0, 1.0, 1.0)  # Magenta: the arm's links are orange.
# Where the Meshcat view looks from, relative to the target: in front, on the +y
# side (where the demo camera starts) and a little above, so that the arm, the
# plate and the camera's path are all in the picture.
_VIEW_EYE_FROM_TARGET = np.array([0.45, 0.85, 0.25])
_VIEW_TARGET_FROM_PLATE = np.array([-0.12, 0.0, 0.3])


@dataclasses.dataclass
class Scenario(ArmSettings):
    """An eye-in-hand scenario for the Viper 850 (see diagrams/arm_*.yaml).

    The servo fields are ServoSettings', the arm's ArmSettings'. ``X_WO`` is the
    target plate's pose in the world (the arm's base is the world origin),
    ``X_CO_desired`` the plate in the camera frame at the goal.
    ``desired_features``: "taught" (rendered at the goal) or "model" (projected).
    ``target`` moves the plate from X_WO (ServoSettings; the rendered plate
    follows it), on a path that the arm can follow with the camera at
    X_CO_desired within its joint position and velocity limits (checked at
    build time); ``occlusion`` puts a dark box in front of some of its disks for
    a while. ``camera_mount`` is the wrist camera's mount on the flange as the
    joint law knows it (``Extrinsics``: the true one, or calibrated by
    ``calibrateHandEye`` from rendered poses, with an optional error on top);
    the default is the plant's camera frame itself. ``faults`` (ArmFaults): noise,
    missed disks, a static occluder over part of a disk, latency.
    """

    diagram: str = "arm_ibvs"
    X_WO: Transform = dataclasses.field(default_factory=Transform)
    X_CO_desired: Transform = dataclasses.field(default_factory=Transform)
    desired_features: str = "taught"
    occlusion: Occlusion = dataclasses.field(default_factory=Occlusion)
    camera_mount: Extrinsics = dataclasses.field(default_factory=Extrinsics)
    faults: ArmFaults = dataclasses.field(default_factory=ArmFaults)


load_scenario = Scenario.Load  # (*, filename=None, data=None) -> Scenario


@dataclasses.dataclass
class Setup:
    """The scenario resolved for the build: validated, poses as RigidTransforms."""

    q_initial: np.ndarray
    X_WO: RigidTransform
    X_CdO: RigidTransform
    camera_config: CameraConfig
    camera: object  # The detector's (possibly miscalibrated) PinholeCamera.
    taught: TaughtGoal | None = None  # Set by build.
    camera_mount: tuple | None = None  # (flange, X̂_NC, X_NC), set by build.


def _camera_config(scenario):
    return frame_camera_config(name="wrist", image_size=scenario.image_size,
                               fov_y_deg=scenario.fov_y_deg,
                               base_frame="viper850::camera_optical", z_far=3.0,
                               renderer=scenario.renderer)


def resolve(scenario):
    """Checks every field once; raises ValueError naming the first bad one."""
    q = scenario.ValidateArmSettings("arm_ibvs")
    check_choice("desired_features", scenario.desired_features, DESIRED_FEATURE_SOURCES)
    X_WO = check_transform("X_WO", scenario.X_WO)
    X_CdO = check_transform("X_CO_desired", scenario.X_CO_desired)
    scenario.occlusion.Validate("occlusion", len(TARGET_POINTS_O))
    scenario.camera_mount.Validate("camera_mount")
    scenario.faults.Validate("faults", len(TARGET_POINTS_O))
    if not isinstance(scenario.target, Fixed):
        check_arm_target_path("target", scenario.target, X_WO=X_WO, X_CdO=X_CdO,
                              duration=scenario.duration, q_initial=q,
                              period=scenario.period)
    config = _camera_config(scenario)
    true_camera = CameraModelFromConfig(config)
    check_points_visible("X_CO_desired", X_CdO.GetAsMatrix4(), TARGET_POINTS_O,
                         true_camera)
    check_scheme_views(scenario.scheme, TARGET_POINTS_O, X_CdO.GetAsMatrix4())
    return Setup(q, X_WO, X_CdO, config, true_camera.Miscalibrated(scenario.intrinsics_error))


def teach(scenario, setup=None):
    """The goal by teaching (``teach_arm_goal``): a TaughtGoal. Raises ValueError
    naming the field at fault."""
    setup = setup or resolve(scenario)
    return teach_arm_goal(p_OP=TARGET_POINTS_O, X_WO=setup.X_WO, X_CdO=setup.X_CdO,
                          q_initial=setup.q_initial, camera_config=setup.camera_config,
                          camera=setup.camera, source=scenario.desired_features,
                          distortion=scenario.lens_distortion)


def build(scenario, *, meshcat=None, taught=None):
    """Returns the BuiltLoop of ``scenario`` (its ``setup.taught`` the goal taught).

    The diagram exports ExportLoopOutputs' outputs (``X_CO`` from the arm's q,
    ``image_points`` = the detected disks, as faulted) and ``q`` (measured),
    ``velocity_command``, ``manipulability``; with a measurement fault also
    ``true_image_points`` (the detector's, before it; ``dropped`` with a dropout).

    Args:
        scenario: a Scenario.
        meshcat: a ``pydrake.geometry.Meshcat`` to draw the scene, the camera's
            path and its frustum in, or None.
        taught: a ``teach(scenario)`` result to reuse (it renders once more
            otherwise).
    """
    setup = resolve(scenario)
    taught = taught or teach(scenario, setup)
    goal = taught.goal
    builder = DiagramBuilder()
    moving = not isinstance(scenario.target, Fixed) or scenario.occlusion.duration > 0.0
    station = AddArmStation(
        builder, X_WO=None if moving else setup.X_WO, q_initial=setup.q_initial,
        dynamics=scenario.dynamics, time_step=scenario.time_step,
        pd_gains=scenario.pd_gains, moving_target=moving)
    target = None
    if moving:
        target = AddTargetMotion(builder, target=scenario.target, X_WO_initial=setup.X_WO,
                                 scene_graph=station.scene_graph,
                                 occlusion=scenario.occlusion, p_OP=TARGET_POINTS_O)
    sensor, _, measurements = AddDiskCamera(
        builder, config=setup.camera_config, camera=setup.camera, plant=station.plant,
        scene_graph=station.scene_graph, distortion=scenario.lens_distortion)
    measurements, fault_outputs = AddArmFaults(
        builder, faults=scenario.faults, measurements=measurements, period=scenario.period,
        camera=setup.camera, scene_graph=station.scene_graph, X_WO=setup.X_WO,
        X_CdO=setup.X_CdO, p_OP=TARGET_POINTS_O, radius=TARGET_DISK_RADIUS)
    X_WC = sensor.GetOutputPort("body_pose_in_world")
    X_CO = AddTrueTargetPose(builder, X_WC=X_WC, target=target, station=station)
    scheme, law = AddServoScheme(builder, settings=scenario, goal=goal,
                                 measurements=measurements, camera=setup.camera,
                                 applied_twist=AddRealizedMotion(
                                     builder, scheme=scenario.scheme,
                                     period=scenario.period, joint_law=scenario.joint_law,
                                     position=station.position,
                                     X_WC=sensor.GetOutputPort("body_pose_in_world")),
                                 X_WC=X_WC, V_WO=target.V_WO if target else None,
                                 X_CO=X_CO)
    if scenario.joint_law == "estimated":
        # Its L̂ is Ĵ_s (k × joints): the image's L_e does not compare with it.
        scheme.true_interaction_matrix = None
    mount = _camera_mount(scenario, setup, station, taught)
    mapper = AddEyeInHandArm(
        builder, station=station, period=scenario.period, scheme=scheme, law=law,
        joint_law=scenario.joint_law, gain=scenario.gain, damping=scenario.damping,
        singular_threshold=scenario.singular_threshold,
        position_limit_time_constant=scenario.position_limit_time_constant,
        near_limit_angle=math.radians(scenario.joint_limit.margin_deg),
        camera_mount=mount)
    ExportLoopOutputs(builder, scheme=scheme, law=law, measurements=measurements,
                      X_CO=X_CO, X_WC=X_WC,
                      command_scale=mapper.GetOutputPort("command_scale"), extra={
                          **(target.extra if target else {}), **fault_outputs,
                          "q": station.position,
                          "limited_joint": mapper.GetOutputPort("limited_joint"),
                          "velocity_command": mapper.GetOutputPort("velocity_command"),
                          **({"joint_margins": mapper.GetOutputPort("joint_margins")}
                             if mapper.HasOutputPort("joint_margins") else {}),
                          "manipulability": mapper.GetOutputPort("manipulability")})
    view = None
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, station.scene_graph, meshcat,
                                       MeshcatVisualizerParams(publish_period=scenario.period))
        CameraPathVisualizer.AddToBuilder(
            builder, meshcat, X_WC, CameraModelFromConfig(setup.camera_config),
            period=scenario.period, color=CAMERA_PATH_COLOR, tube_radius=0.003,
            path_redraw_period=0.5)
        target = setup.X_WO.translation() + _VIEW_TARGET_FROM_PLATE
        view = (target + _VIEW_EYE_FROM_TARGET, target)
    diagram = builder.Build()
    diagram.set_name(f"arm_ibvs_{scenario.scheme.name}_{scenario.dynamics}")
    interaction = getattr(scenario.scheme, "interaction", None)
    return BuiltLoop(
        diagram=diagram, setup=dataclasses.replace(setup, taught=taught,
                                                       camera_mount=mount), goal=goal,
        X_CdO=setup.X_CdO, camera=setup.camera,
        depth_limit=depth_limit(scenario, goal.Z_star, goal.Z_initial),
        title=f"arm_ibvs {scenario.scheme.name}"
              f" ({', '.join(filter(None, (interaction, scenario.dynamics)))})",
        view=view, joint_limit=scenario.joint_limit)


def _camera_mount(scenario, setup, station, taught):
    """(link6, X̂_NC, X_NC) for AddEyeInHandArm, or None for the exact mount."""
    if scenario.camera_mount.is_exact:
        return None
    flange = station.plant.GetFrameByName("link6", station.arm)
    context = station.plant.CreateDefaultContext()
    X_NC = station.camera_frame.CalcPose(context, flange).GetAsMatrix4()
    X_NC_hat = law_camera_mount(
        "camera_mount", scenario.camera_mount, X_NC=X_NC, p_OP=TARGET_POINTS_O,
        make_probe=lambda: RenderedProbe(camera_config=setup.camera_config,
                                         camera=setup.camera,
                                         q_initial=setup.q_initial, X_WO=setup.X_WO,
                                         distortion=scenario.lens_distortion),
        q_center=setup.q_initial if taught.q_desired is None else taught.q_desired,
        lower=station.position_lower_limits, upper=station.position_upper_limits)
    return flange, X_NC_hat, X_NC


def _mount_error(camera_mount):
    """How far the law's camera mount is from the true one, where it is not the
    plant's own."""
    if camera_mount is None:
        return {}
    _, X_NC_hat, X_NC = camera_mount
    dp, dtheta = pose_error(X_NC_hat, X_NC)
    return {"camera_mount_error_mm": 1e3 * float(dp),
            "camera_mount_error_deg": math.degrees(float(dtheta))}


def simulate(scenario, *, built=None, simulator_hook=None, stop_when_lost=True):
    """Runs the loop period by period (``run_servo_loop``). Returns a RunResult;
    the summary's pose error compares the camera pose from the plant's final q
    with X_CO_desired."""
    built = built or build(scenario)
    # A missed disk is a lost sample the law rides through (zero twist), not an end.
    run = run_built_loop(built, scenario, simulator_hook=simulator_hook,
                         stop_when_lost=stop_when_lost,
                         ride_through_lost=scenario.faults.dropout_probability > 0.0)
    trace = run.trace
    q = trace[[f"q{i}" for i in range(1, 7)]]
    q_final = q[-1] if len(q) else np.full(6, np.nan)
    dp = dtheta = math.nan
    if len(q):
        dp, dtheta = pose_error(final_X_CO(built.diagram, trace, q_final),
                                built.X_CdO.GetAsMatrix4())
    q_desired = built.setup.taught.q_desired
    summary = {
        **summarize_run(run, scenario), "joint_law": scenario.joint_law,
        "dynamics": scenario.dynamics, "desired_features": scenario.desired_features,
        "intrinsics_error": scenario.intrinsics_error,
        "final_pose_error_mm": 1e3 * float(dp),
        "final_pose_error_deg": math.degrees(float(dtheta)),
        "q_final": [float(v) for v in q_final],
        "q_desired": None if q_desired is None else [float(v) for v in q_desired],
        **_mount_error(built.setup.camera_mount), **fault_summary(scenario.faults, trace),
    }
    return RunResult(trace, summary)


def run(scenario, out_dir, *, meshcat=False):
    """Simulates ``scenario`` and writes trace.csv, summary.json, plots.png and
    meshcat.html (a recording that plays offline) into ``out_dir``; with
    ``meshcat=True`` the scene is also served live while it runs. Returns the
    summary."""
    return run_and_write(scenario, out_dir, build=build, simulate=simulate, live=meshcat)
