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

from drake_vs.checks import (
    check_choice,
    check_non_negative,
    check_range,
    check_shape,
    check_transform,
)
from drake_vs.loops import (
    AddDiskCamera,
    AddEyeInHandArm,
    AddServoScheme,
    BuiltLoop,
    ExportLoopOutputs,
    RunResult,
    ServoSettings,
    check_points_visible,
    depth_limit,
    run_and_write,
    run_built_loop,
    summarize_run,
)
from drake_vs.loops.robots import AddRealizedMotion, check_joint_law
from drake_vs.loops.scene_checks import check_fov_y_deg, check_image_size, check_scheme_views
from drake_vs.loops.stall import JointLimitStop
from drake_vs.loops.target_configs import Fixed, Occlusion
from drake_vs.loops.target_motion import AddTargetMotion, AddTrueTargetPose, final_X_CO
from drake_vs.loops.teach import DESIRED_FEATURE_SOURCES, TaughtGoal, teach_arm_goal
from drake_vs.scenes.arm import (
    TARGET_POINTS_O,
    VIPER850_POSITION_LOWER,
    VIPER850_POSITION_UPPER,
    VIPER850_Q_READY,
)
from drake_vs.scenes.arm_station import ARM_DYNAMICS, RENDERER_NAME, AddArmStation, PdGains
from drake_vs.scenes.rgbd_camera import CameraModelFromConfig
from drake_vs.scenes.arm_reach import check_arm_target_path
from drake_vs.spatial import pose_error
from drake_vs.systems import CameraPathVisualizer

CAMERA_PATH_COLOR = Rgba(1.0, 0.0, 1.0, 1.0)  # Magenta: the arm's links are orange.
# Where the Meshcat view looks from, relative to the target: in front, on the +y
# side (where the demo camera starts) and a little above, so that the arm, the
# plate and the camera's path are all in the picture.
_VIEW_EYE_FROM_TARGET = np.array([0.45, 0.85, 0.25])
_VIEW_TARGET_FROM_PLATE = np.array([-0.12, 0.0, 0.3])


@dataclasses.dataclass
class Scenario(ServoSettings):
    """An eye-in-hand scenario for the Viper 850 (see diagrams/arm_*.yaml).

    The servo fields (``scheme``, ``gain``, ``period``, ``max_steps``,
    ``stop_error``, ``divergence_depth_ratio``, ``max_wall_s``) are ServoSettings'.
    ``image_size`` [px] and ``fov_y_deg`` keep to ``check_image_size`` and
    ``check_fov_y_deg``; ``time_step`` is in [0.1 ms, period]. ``X_WO`` is the
    target plate's pose in the world (the arm's base is the world origin),
    ``X_CO_desired`` the plate in the camera frame at the goal, ``q_initial`` the
    arm's start [rad]. ``dynamics`` is "kinematic" or "dynamic" (the plant with
    joint PD control, ``time_step``, ``pd_gains``). ``desired_features``: "taught"
    (rendered at the goal) or "model" (projected). ``intrinsics_error``: the
    detector's intrinsics (f_x, f_y, c_u, c_v) are the true ones × (1 + error).
    ``joint_law``: the arm follows the law's camera twist ("twist", 34.35),
    applies q̇ = −λ Ĵ_s⁺ e with Ĵ_s = L̂ ᶜX_N J(q) ("direct", 34.38; then the
    trace's twist columns are the law's −λ L̂⁺ e, not applied), or with Ĵ_s
    learned from its joints' motion ("estimated", the end of 34.9; then the
    twist columns are q̇). ``damping``,
    ``singular_threshold`` and ``position_limit_time_constant`` (in (period, 10 s])
    are the JointSpaceMapper's. ``q_initial`` is within the joint limits.
    ``joint_limit`` (a JointLimitStop) says when a joint held
    at its limit ends the run with ``joint_limit``. ``target`` moves the plate
    from X_WO (ServoSettings; the rendered plate follows it), on a path that the
    arm can follow with the camera at X_CO_desired within its joint position and
    velocity limits (checked at build time); ``occlusion`` puts a dark box in
    front of some of its disks for a while.
    """

    diagram: str = "arm_ibvs"
    gain: float = 3.0
    period: float = 1.0 / 30.0
    max_steps: int = 300
    divergence_depth_ratio: float = 5.0
    image_size: list[int] = dataclasses.field(default_factory=lambda: [320, 240])
    fov_y_deg: float = 45.0
    q_initial: list[float] = dataclasses.field(
        default_factory=lambda: list(VIPER850_Q_READY))
    X_WO: Transform = dataclasses.field(default_factory=Transform)
    X_CO_desired: Transform = dataclasses.field(default_factory=Transform)
    joint_law: str = "twist"
    dynamics: str = "kinematic"
    time_step: float = 2e-3
    pd_gains: PdGains = dataclasses.field(default_factory=PdGains)
    desired_features: str = "taught"
    intrinsics_error: float = 0.0
    damping: float = 0.0
    singular_threshold: float = 0.0
    position_limit_time_constant: float = 0.1
    joint_limit: JointLimitStop = dataclasses.field(default_factory=JointLimitStop)
    occlusion: Occlusion = dataclasses.field(default_factory=Occlusion)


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


def _camera_config(scenario):
    width, height = scenario.image_size
    return CameraConfig(name="wrist", width=width, height=height,
                        focal=CameraConfig.FovDegrees(y=scenario.fov_y_deg),
                        depth=True, z_near=0.05, z_far=3.0,
                        renderer_name=RENDERER_NAME, renderer_class="RenderEngineVtk",
                        X_PB=Transform(base_frame="viper850::camera_optical"))


def resolve(scenario):
    """Checks every field once; raises ValueError naming the first bad one."""
    scenario.ValidateServoSettings("arm_ibvs")
    scenario.joint_limit.Validate("joint_limit")
    check_fov_y_deg("fov_y_deg", scenario.fov_y_deg)
    # time_step ≥ 0.1 ms: the plant costs ~0.1 wall s per simulated s at 2 ms and
    # ~1 s at 0.1 ms (measured, 2 cores), so ~10 s at 0.01 ms, for what 1 ms
    # already gives (arm_ibvs.yaml).
    check_range("time_step", scenario.time_step, at_least=1e-4, at_most=scenario.period,
                unit=" s", why="≤ the period")
    # q̇ is held over a period: a step of length T toward a limit at most T/τ of
    # the way there never crosses it only if T < τ. Beyond 10 s every joint moves
    # at most (distance to its limit)/τ, a tenth of a rad/s: a frozen arm.
    check_range("position_limit_time_constant", scenario.position_limit_time_constant,
                above=scenario.period, at_most=10.0, unit=" s", why="> the period")
    for name in ("kp", "kd"):  # AddArmStation's rule, checked before teaching.
        gains = getattr(scenario.pd_gains, name, None)
        gains = check_shape(f"pd_gains.{name}", [gains] if np.isscalar(gains) else gains,
                            (None,))
        if len(gains) not in (1, 6) or np.any(gains < 0):
            raise ValueError(f"pd_gains.{name}: expected 1 or 6 values ≥ 0, got "
                             f"{gains.tolist()}")
    check_choice("dynamics", scenario.dynamics, ARM_DYNAMICS)
    check_joint_law(scenario.joint_law, scenario.scheme, scenario.gain, scenario.law)
    check_choice("desired_features", scenario.desired_features, DESIRED_FEATURE_SOURCES)
    check_non_negative("damping", scenario.damping)
    check_non_negative("singular_threshold", scenario.singular_threshold)
    check_range("intrinsics_error", scenario.intrinsics_error, above=-0.5, below=0.5)
    if len(scenario.image_size) != 2:
        raise ValueError(f"image_size: expected [width, height], got {scenario.image_size!r}")
    check_image_size("image_size", *scenario.image_size, sides=("[0]", "[1]"))
    q = check_shape("q_initial", scenario.q_initial, (6,))
    for i, (q_i, lower, upper) in enumerate(zip(q, VIPER850_POSITION_LOWER,
                                                 VIPER850_POSITION_UPPER)):
        if not lower <= q_i <= upper:
            raise ValueError(
                f"q_initial[{i}]: joint{i + 1} at {math.degrees(q_i):.4g}° is outside "
                f"its range [{math.degrees(lower):.4g}°, {math.degrees(upper):.4g}°]")
    X_WO = check_transform("X_WO", scenario.X_WO)
    X_CdO = check_transform("X_CO_desired", scenario.X_CO_desired)
    scenario.occlusion.Validate("occlusion", len(TARGET_POINTS_O))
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
                          camera=setup.camera, source=scenario.desired_features)


def build(scenario, *, meshcat=None, taught=None):
    """Returns the BuiltLoop of ``scenario`` (its ``setup.taught`` the goal taught).

    The diagram exports ExportLoopOutputs' outputs (``X_CO`` from the arm's q,
    ``image_points`` = the detected disks) and ``q`` (measured),
    ``velocity_command``, ``manipulability``.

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
        scene_graph=station.scene_graph)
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
    mapper = AddEyeInHandArm(
        builder, station=station, period=scenario.period, scheme=scheme, law=law,
        joint_law=scenario.joint_law, gain=scenario.gain, damping=scenario.damping,
        singular_threshold=scenario.singular_threshold,
        position_limit_time_constant=scenario.position_limit_time_constant,
        near_limit_angle=math.radians(scenario.joint_limit.margin_deg))
    ExportLoopOutputs(builder, scheme=scheme, law=law, measurements=measurements,
                      X_CO=X_CO, X_WC=X_WC,
                      command_scale=mapper.GetOutputPort("command_scale"), extra={
                          **(target.extra if target else {}), "q": station.position,
                          "limited_joint": mapper.GetOutputPort("limited_joint"),
                          "velocity_command": mapper.GetOutputPort("velocity_command"),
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
        diagram=diagram, setup=dataclasses.replace(setup, taught=taught), goal=goal,
        X_CdO=setup.X_CdO, camera=setup.camera,
        depth_limit=depth_limit(scenario, goal.Z_star, goal.Z_initial),
        title=f"arm_ibvs {scenario.scheme.name}"
              f" ({', '.join(filter(None, (interaction, scenario.dynamics)))})",
        view=view, joint_limit=scenario.joint_limit)


def simulate(scenario, *, built=None, simulator_hook=None, stop_when_lost=True):
    """Runs the loop period by period (``run_servo_loop``). Returns a RunResult;
    the summary's pose error compares the camera pose from the plant's final q
    with X_CO_desired."""
    built = built or build(scenario)
    run = run_built_loop(built, scenario, simulator_hook=simulator_hook,
                         stop_when_lost=stop_when_lost)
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
    }
    return RunResult(trace, summary)


def run(scenario, out_dir, *, meshcat=False):
    """Simulates ``scenario`` and writes trace.csv, summary.json, plots.png and
    meshcat.html (a recording that plays offline) into ``out_dir``; with
    ``meshcat=True`` the scene is also served live while it runs. Returns the
    summary."""
    return run_and_write(scenario, out_dir, build=build, simulate=simulate, live=meshcat)
