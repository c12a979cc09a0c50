"""Eye-to-hand visual servoing on the Viper 850 (34.9, Fig. 34.15b): a fixed,
rendered RGB-D camera watches four coloured disks on a plate on the arm's flange,
and the arm moves the markers to the image they were shown at.

fixed camera (RgbdSensor on the world frame) → FeatureDetector → scheme → law →
JointSpaceMapper with G = −ᶜX_N ᴺJ(q) (34.36, ᶜX_N by PnP of the markers) or
G = −ᶜX_0 ⁰J(q) (34.37, a constant ᶜX_0: true, calibrated by OpenCV's
``calibrateRobotWorldHandEye`` from rendered poses, or coarse) → the arm station.
``joint_law: direct`` applies q̇ = −λ (L̂ G)⁺ e (34.38), ``twist`` q̇ = G⁺ v_c of
the law's v_c; the trace's ``joint_margin_sym``, ``joint_margin_eig`` are the
direct law's 34.39/34.40 margins against the true J_s.
"""

import dataclasses
import math

import numpy as np
from pydrake.common.schema import Transform
from pydrake.common.value import AbstractValue
from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Rgba
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource

from drake_vs.checks import check_choice, check_transform
from drake_vs.loops import (
    AddDiskCamera,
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
from drake_vs.loops.calibration import calibration_configurations, calibrate_world_camera
from drake_vs.loops.extrinsic_configs import Extrinsics
from drake_vs.loops.probe import RenderedProbe
from drake_vs.loops.robots import AddEyeToHandArm
from drake_vs.loops.scene_checks import check_scheme_views
from drake_vs.loops.target_configs import Fixed
from drake_vs.loops.target_motion import final_X_CO
from drake_vs.loops.teach import DESIRED_FEATURE_SOURCES, TaughtGoal, teach_eye_to_hand_goal
from drake_vs.loops.tracking_configs import NoCompensation
from drake_vs.scenes.arm_station import AddArmStation
from drake_vs.scenes.eye_to_hand_ik import solve_tool_pose_ik
from drake_vs.scenes.rgbd_camera import CameraModelFromConfig
from drake_vs.scenes.tool_markers import TOOL_MARKER_POINTS_M, VIPER850_X_6M
from drake_vs.scenes.world_camera import EYE_TO_HAND_X_WC, world_camera_config
from drake_vs.spatial import inverse_pose, pose_error
from drake_vs.systems import (
    CameraPathVisualizer,
    FramePoseFromPositions,
    PoseEstimator,
    RelativePose,
)

EYE_TO_HAND_JACOBIANS = ("pnp", "extrinsic")
MARKER_PATH_COLOR = Rgba(1.0, 0.0, 1.0, 1.0)
CAMERA_COLOR = Rgba(0.1, 0.6, 1.0, 1.0)


@dataclasses.dataclass
class Scenario(ArmSettings):
    """An eye-to-hand scenario for the Viper 850 (see diagrams/arm_eye_to_hand*.yaml).

    The servo fields are ServoSettings', the arm's ArmSettings' (``q_initial``
    is where the inverse kinematics starts). ``X_WC`` is the fixed camera in
    the world (the arm's base, frame 0, is the world origin); ``X_CM_desired``
    and ``X_CM_initial`` the marker plate's pose in the camera at the goal and
    at the start (the arm placed there by inverse kinematics).
    ``desired_features``: "taught" (rendered at the goal) or "model".
    ``jacobian``: "pnp" (ᶜX_N from PnP of the markers each sample, 34.36) or
    "extrinsic" (the constant ᶜX_0 of ``extrinsics``, 34.37). A fixed camera
    has no target motion to track: ``target`` and ``tracking`` keep their
    defaults.
    """

    diagram: str = "arm_eye_to_hand"
    joint_law: str = "direct"
    image_size: list[int] = dataclasses.field(default_factory=lambda: [640, 480])
    X_WC: Transform = dataclasses.field(default_factory=lambda: Transform(EYE_TO_HAND_X_WC))
    X_CM_desired: Transform = dataclasses.field(default_factory=Transform)
    X_CM_initial: Transform = dataclasses.field(default_factory=Transform)
    desired_features: str = "taught"
    jacobian: str = "extrinsic"
    extrinsics: Extrinsics = dataclasses.field(default_factory=Extrinsics)


load_scenario = Scenario.Load  # (*, filename=None, data=None) -> Scenario


@dataclasses.dataclass
class Setup:
    """The scenario resolved for the build: validated, the arm's start and goal."""

    q_initial: np.ndarray
    q_desired: np.ndarray
    X_WC: RigidTransform
    X_CdM: RigidTransform
    X_CM_initial: RigidTransform
    camera_config: object
    camera: object
    taught: TaughtGoal | None = None  # Set by build, with the two below.
    X_C0_hat: np.ndarray | None = None
    X_NM_hat: np.ndarray | None = None


def resolve(scenario):
    """Checks every field once; raises ValueError naming the first bad one."""
    q_seed = scenario.ValidateArmSettings("arm_eye_to_hand")
    if not isinstance(scenario.target, Fixed):
        raise ValueError("target: the eye-to-hand camera watches the arm's own "
                         "markers; a moving target is for the eye-in-hand loops")
    if not isinstance(scenario.tracking, NoCompensation):
        raise ValueError("tracking: a fixed camera watching the arm's markers has "
                         "no target motion to compensate")
    if scenario.joint_law not in ("direct", "twist"):
        raise ValueError(f"joint_law: the eye-to-hand arm takes 'direct' or 'twist', "
                         f"got {scenario.joint_law!r}")
    check_choice("desired_features", scenario.desired_features, DESIRED_FEATURE_SOURCES)
    check_choice("jacobian", scenario.jacobian, EYE_TO_HAND_JACOBIANS)
    scenario.extrinsics.Validate("extrinsics")
    X_WC = check_transform("X_WC", scenario.X_WC)
    X_CdM = check_transform("X_CM_desired", scenario.X_CM_desired)
    X_CM_initial = check_transform("X_CM_initial", scenario.X_CM_initial)
    config = world_camera_config(name="fixed", X_WC=X_WC, width=scenario.image_size[0],
                                 height=scenario.image_size[1],
                                 fov_y_deg=scenario.fov_y_deg,
                                 renderer=scenario.renderer)
    camera = CameraModelFromConfig(config)
    for field, X_CM in (("X_CM_desired", X_CdM), ("X_CM_initial", X_CM_initial)):
        check_points_visible(field, X_CM.GetAsMatrix4(), TOOL_MARKER_POINTS_M, camera)
        if not X_CM.rotation().matrix()[:, 2] @ -X_CM.translation() > 0.0:
            raise ValueError(f"{field}: the markers' face (+Z_M) looks away from the "
                             f"camera")
    check_scheme_views(scenario.scheme, TOOL_MARKER_POINTS_M, X_CdM.GetAsMatrix4(),
                       X_CM_initial.GetAsMatrix4())
    plant = _kinematics()
    q_desired = solve_tool_pose_ik(plant.plant, plant.arm, plant.marker_frame, X_CdM,
                                   X_WC, q_seed, field="X_CM_desired")
    q_initial = solve_tool_pose_ik(plant.plant, plant.arm, plant.marker_frame,
                                   X_CM_initial, X_WC, q_desired, field="X_CM_initial")
    return Setup(q_initial, q_desired, X_WC, X_CdM, X_CM_initial, config,
                 camera.Miscalibrated(scenario.intrinsics_error))


def _kinematics():
    """An ArmStation's plant with the markers (in a throwaway builder)."""
    return AddArmStation(DiagramBuilder(), X_WO=None, moving_target=True,
                         tool_markers=True, q_initial=np.zeros(6))


def _probe(setup, distortion=None):
    return RenderedProbe(camera_config=setup.camera_config, camera=setup.camera,
                         q_initial=setup.q_initial, X_WO=None, moving_target=True,
                         tool_markers=True, distortion=distortion)


def _law_extrinsics(scenario, setup, probe):
    """(X̂_C0, X̂_NM) the law uses: true or calibrated, then the camera moved by
    ``extrinsics.error`` (X̂_WC = X_WC · E, so X̂_C0 = E⁻¹ X̂_C0)."""
    X_C0, X_NM = inverse_pose(setup.X_WC.GetAsMatrix4()), VIPER850_X_6M
    config = scenario.extrinsics
    if config.source == "calibrated":
        station = probe.station
        calibration = calibrate_world_camera(
            "extrinsics", probe, TOOL_MARKER_POINTS_M, calibration_configurations(
                setup.q_desired, num=config.calibration_poses,
                spread_deg=config.calibration_spread_deg, seed=config.seed,
                lower=station.position_lower_limits, upper=station.position_upper_limits))
        X_C0, X_NM = calibration.X_C0, calibration.X_NM
    E = config.error.GetDeterministicValue().GetAsMatrix4()
    return inverse_pose(E) @ X_C0, X_NM


def build(scenario, *, meshcat=None):
    """Returns the BuiltLoop of ``scenario``; the diagram exports
    ExportLoopOutputs' outputs (``X_CO`` the markers' true pose X_CM, ``X_WC``
    the fixed camera) and ``q``, ``limited_joint``, ``velocity_command``,
    ``joint_margins`` (direct law)."""
    setup = resolve(scenario)
    probe = _probe(setup, scenario.lens_distortion)
    taught = teach_eye_to_hand_goal(
        probe, p_MP=TOOL_MARKER_POINTS_M, q_desired=setup.q_desired,
        q_initial=setup.q_initial, X_CM_desired=setup.X_CdM,
        X_CM_initial=setup.X_CM_initial, source=scenario.desired_features)
    X_C0_hat, X_NM_hat = _law_extrinsics(scenario, setup, probe)
    goal = taught.goal
    builder = DiagramBuilder()
    station = AddArmStation(builder, X_WO=None, moving_target=True, tool_markers=True,
                            q_initial=setup.q_initial, dynamics=scenario.dynamics,
                            time_step=scenario.time_step, pd_gains=scenario.pd_gains)
    _, _, measurements = AddDiskCamera(
        builder, config=setup.camera_config, camera=setup.camera, plant=station.plant,
        scene_graph=station.scene_graph, distortion=scenario.lens_distortion)
    X_WC = builder.AddNamedSystem("X_WC", ConstantValueSource(
        AbstractValue.Make(setup.X_WC))).get_output_port()
    X_CM = _add_true_marker_pose(builder, station, X_WC)
    scheme, law = AddServoScheme(builder, settings=scenario, goal=goal,
                                 measurements=measurements, camera=setup.camera)
    tool_pose = None
    if scenario.jacobian == "pnp":
        # PnP of the markers expressed in the flange frame N gives ᶜX_N directly.
        p_NP = (X_NM_hat[:3, :3] @ TOOL_MARKER_POINTS_M.T).T + X_NM_hat[:3, 3]
        pnp = builder.AddNamedSystem("tool_pose", PoseEstimator(p_OP=p_NP))
        builder.Connect(measurements.features, pnp.GetInputPort("features"))
        builder.Connect(measurements.visibility, pnp.GetInputPort("visibility"))
        tool_pose = pnp.GetOutputPort("X_CO")
    mapper = AddEyeToHandArm(
        builder, station=station, period=scenario.period, scheme=scheme, law=law,
        joint_law=scenario.joint_law, gain=scenario.gain, X_C0_hat=X_C0_hat,
        X_C0=inverse_pose(setup.X_WC.GetAsMatrix4()), tool_pose=tool_pose,
        damping=scenario.damping,
        position_limit_time_constant=scenario.position_limit_time_constant,
        near_limit_angle=math.radians(scenario.joint_limit.margin_deg))
    extra = {"q": station.position, "limited_joint": mapper.GetOutputPort("limited_joint"),
             "velocity_command": mapper.GetOutputPort("velocity_command")}
    if mapper.HasOutputPort("joint_margins"):
        extra["joint_margins"] = mapper.GetOutputPort("joint_margins")
    ExportLoopOutputs(builder, scheme=scheme, law=law, measurements=measurements,
                      X_CO=X_CM, X_WC=X_WC,
                      command_scale=mapper.GetOutputPort("command_scale"), extra=extra)
    view = _add_meshcat(builder, meshcat, station, setup, X_WC, scenario.period)
    diagram = builder.Build()
    diagram.set_name(f"arm_eye_to_hand_{scenario.scheme.name}_{scenario.jacobian}")
    return BuiltLoop(
        diagram=diagram, setup=dataclasses.replace(setup, taught=taught,
                                                   X_C0_hat=X_C0_hat, X_NM_hat=X_NM_hat),
        goal=goal, X_CdO=setup.X_CdM, camera=setup.camera,
        depth_limit=depth_limit(scenario, goal.Z_star, goal.Z_initial),
        title=f"arm_eye_to_hand {scenario.scheme.name} ({scenario.joint_law}, "
              f"{scenario.jacobian}, {scenario.extrinsics.source})",
        view=view, joint_limit=scenario.joint_limit)


def _add_true_marker_pose(builder, station, X_WC):
    """X_CM = X_WC⁻¹ · X_WM(q), the markers' true pose in the camera."""
    X_WM = builder.AddNamedSystem("X_WM", FramePoseFromPositions(
        plant=station.plant, model_instance=station.arm,
        frame_A=station.plant.world_frame(), frame_B=station.marker_frame,
        output_name="X_WM"))
    builder.Connect(station.position, X_WM.get_input_port())
    pose = builder.AddNamedSystem("X_CO", RelativePose(output_name="X_CO"))
    builder.Connect(X_WC, pose.GetInputPort("X_WA"))
    builder.Connect(X_WM.GetOutputPort("X_WM"), pose.GetInputPort("X_WB"))
    return pose.GetOutputPort("X_CO")


def _add_meshcat(builder, meshcat, station, setup, X_WC, period):
    """The scene, the fixed camera's frustum and the markers' path; the view."""
    if meshcat is None:
        return None
    MeshcatVisualizer.AddToBuilder(builder, station.scene_graph, meshcat,
                                   MeshcatVisualizerParams(publish_period=period))
    CameraPathVisualizer.AddToBuilder(builder, meshcat, X_WC, setup.camera,
                                      period=period, color=CAMERA_COLOR,
                                      frustum_depth=0.15, name="fixed_camera")
    X_WM = builder.GetSubsystemByName("X_WM").GetOutputPort("X_WM")
    CameraPathVisualizer.AddToBuilder(builder, meshcat, X_WM, setup.camera,
                                      period=period, path="/markers",
                                      color=MARKER_PATH_COLOR, frustum_depth=0.02,
                                      tube_radius=0.003, path_redraw_period=0.5,
                                      name="marker_path")
    target = setup.X_WC.multiply(setup.X_CdM).translation()
    eye = setup.X_WC.translation()
    return (0.5 * (eye + target) + [0.2, 1.2, 0.4], target)


def simulate(scenario, *, built=None, simulator_hook=None, stop_when_lost=True):
    """Runs the loop period by period (``run_servo_loop``). Returns a RunResult;
    the summary adds the final marker pose error, the errors of the law's
    extrinsic ᶜX_0 (34.37) and markers' mount ᴺX_M (34.36: PnP's model) and the
    final q."""
    built = built or build(scenario)
    run = run_built_loop(built, scenario, simulator_hook=simulator_hook,
                         stop_when_lost=stop_when_lost)
    trace, setup = run.trace, built.setup
    dp = dtheta = math.nan
    if len(trace):
        dp, dtheta = pose_error(final_X_CO(built.diagram, trace, None),
                                setup.X_CdM.GetAsMatrix4())
    ep, etheta = pose_error(setup.X_C0_hat, inverse_pose(setup.X_WC.GetAsMatrix4()))
    mp, mtheta = pose_error(setup.X_NM_hat, VIPER850_X_6M)
    q = trace[[f"q{i}" for i in range(1, 7)]]
    summary = {
        **summarize_run(run, scenario), "joint_law": scenario.joint_law,
        "jacobian": scenario.jacobian, "extrinsics": scenario.extrinsics.source,
        "dynamics": scenario.dynamics,
        "final_pose_error_mm": 1e3 * float(dp),
        "final_pose_error_deg": math.degrees(float(dtheta)),
        "extrinsic_error_mm": 1e3 * float(ep),
        "extrinsic_error_deg": math.degrees(float(etheta)),
        "marker_mount_error_mm": 1e3 * float(mp),
        "marker_mount_error_deg": math.degrees(float(mtheta)),
        "q_final": [float(v) for v in (q[-1] if len(q) else np.full(6, np.nan))],
    }
    return RunResult(trace, summary)


def run(scenario, out_dir, *, meshcat=False):
    """Simulates ``scenario`` and writes trace.csv, summary.json, plots.png and
    meshcat.html into ``out_dir``; with ``meshcat=True`` the scene is also served
    live while it runs. Returns the summary."""
    return run_and_write(scenario, out_dir, build=build, simulate=simulate, live=meshcat)
