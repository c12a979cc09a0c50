"""Eye-in-hand visual servoing on the Viper 850: the arm servoes its rendered wrist
camera to the image it was shown — IBVS on the disks by default; PBVS with the
pose by PnP, or 2.5-D with the homography, from the same images (``scheme``).

rendered wrist camera (RgbdSensor on ``link6`` at ``camera_optical``) →
FeatureDetector → InteractionMatrixEstimator → VisualServoController →
JointSpaceMapper (camera twist, q → q̇) → the arm station (``AddArmStation``:
kinematic ∫q̇, or the dynamic plant tracking ∫q̇ with its joint PD controllers).

The desired features are taught by showing (34.7) by default: the arm is placed
(inverse kinematics) where the camera sees the target at ``X_CO_desired``, the
scene is rendered once and the disks detected; s* and Z* are what the detector
measured there, through the same (possibly miscalibrated) intrinsics as the loop.
``desired_features: model`` projects the target model instead.
"""

import dataclasses
import math

import numpy as np
from pydrake.common.schema import Transform
from pydrake.geometry import Rgba
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ZeroOrderHold
from pydrake.systems.sensors import CameraConfig

from drake_vs.diagrams import _arm_teach
from drake_vs.diagrams._arm_schemes import ARM_SCHEMES
from drake_vs.diagrams._arm_teach import add_camera_and_detector, model_camera
from drake_vs.diagrams._scenario import (
    check_finite_pose,
    check_points_visible,
    check_positive_number,
    check_servo_fields,
    load_scenario_file,
)
from drake_vs.diagrams._schemes import add_controller
from drake_vs.diagrams._servo_run import run_servo_loop
from drake_vs.scenes.arm import TARGET_POINTS_O, VIPER850_Q_READY
from drake_vs.scenes.arm_station import (
    ARM_DYNAMICS,
    RENDERER_NAME,
    AddArmStation,
    PdGains,
)
from drake_vs.scenes.rgbd_camera import CameraModelFromConfig
from drake_vs.spatial import theta_u_from_rotation
from drake_vs.systems import JointSpaceMapper
from drake_vs.systems.frame_pose import FramePoseFromPositions

DEPTH_SOURCES = ("measured", "desired")
CAMERA_PATH_COLOR = Rgba(1.0, 0.0, 1.0, 1.0)
DESIRED_FEATURE_SOURCES = ("taught", "model")


@dataclasses.dataclass
class Scenario:
    """An eye-in-hand IBVS scenario for the Viper 850 (see diagrams/arm_ibvs.yaml).

    ``X_WO`` is the target plate's pose in the world (the arm's base is the world
    origin), ``X_CO_desired`` the plate in the camera frame at the goal, ``q_initial``
    the arm's start [rad]. ``scheme``: ``ibvs_points``, ``pbvs_cto``,
    ``pbvs_cstar_tc`` or ``hybrid_25d`` (``_arm_schemes.ARM_SCHEMES``).
    ``dynamics`` is "kinematic" or "dynamic" (the plant with
    joint PD control, ``time_step``, ``pd_gains``). ``depth``: the L̂ estimator's Z
    from the depth image ("measured") or Z* ("desired"). ``desired_features``:
    "taught" (rendered at the goal) or "model" (projected). ``intrinsics_error``: the
    detector's intrinsics (f_x, f_y, c_u, c_v) are the true ones × (1 + error).

    A run stops when ‖e‖ < stop_error (``converged``), after max_steps
    (``max_steps``), when a disk is lost (``features_lost``) or a depth exceeds
    divergence_depth_ratio × the largest initial or desired depth (``diverged``).
    """

    diagram: str = "arm_ibvs"
    scheme: str = "ibvs_points"
    interaction: str = "current"
    gain: float = 3.0
    period: float = 1.0 / 30.0
    max_steps: int = 300
    stop_error: float = 1e-6
    image_size: list[int] = dataclasses.field(default_factory=lambda: [320, 240])
    fov_y_deg: float = 45.0
    q_initial: list[float] = dataclasses.field(
        default_factory=lambda: list(VIPER850_Q_READY))
    X_WO: Transform = dataclasses.field(default_factory=Transform)
    X_CO_desired: Transform = dataclasses.field(default_factory=Transform)
    dynamics: str = "kinematic"
    time_step: float = 2e-3
    pd_gains: PdGains = dataclasses.field(default_factory=PdGains)
    depth: str = "measured"
    desired_features: str = "taught"
    intrinsics_error: float = 0.0
    damping: float = 0.0
    singular_threshold: float = 0.0
    position_limit_time_constant: float = 0.1
    divergence_depth_ratio: float = 5.0


def load_scenario(*, filename=None, data=None):
    """Loads a Scenario from a YAML file or string."""
    return load_scenario_file(Scenario, filename=filename, data=data)


@dataclasses.dataclass
class _Resolved:
    q_initial: np.ndarray
    X_WO: RigidTransform
    X_CdO: RigidTransform
    camera_config: CameraConfig


def _camera_config(scenario):
    width, height = scenario.image_size
    return CameraConfig(name="wrist", width=width, height=height,
                        focal=CameraConfig.FovDegrees(y=scenario.fov_y_deg),
                        depth=True, z_near=0.05, z_far=3.0,
                        renderer_name=RENDERER_NAME, renderer_class="RenderEngineVtk",
                        X_PB=Transform(base_frame="viper850::camera_optical"))


def _check_choice(name, value, choices):
    if value not in choices:
        raise ValueError(f"{name}: unknown {value!r}; expected one of {choices}")


def validate(scenario):
    """Checks every field; raises ValueError naming the first bad one."""
    check_servo_fields(scenario, "arm_ibvs")
    check_positive_number("fov_y_deg", scenario.fov_y_deg)
    check_positive_number("time_step", scenario.time_step)
    check_positive_number("position_limit_time_constant",
                          scenario.position_limit_time_constant)
    if scenario.position_limit_time_constant <= scenario.period:
        # q̇ is held over a period: a step of length T toward a limit at most
        # T/τ of the way there never crosses it only if T < τ.
        raise ValueError(
            f"position_limit_time_constant: must exceed the period "
            f"{scenario.period:.4g} s, got {scenario.position_limit_time_constant!r}")
    _check_choice("scheme", scenario.scheme, tuple(ARM_SCHEMES))
    _check_choice("dynamics", scenario.dynamics, ARM_DYNAMICS)
    _check_choice("depth", scenario.depth, DEPTH_SOURCES)
    _check_choice("desired_features", scenario.desired_features, DESIRED_FEATURE_SOURCES)
    for name in ("damping", "singular_threshold"):
        value = getattr(scenario, name)
        if not (isinstance(value, (int, float)) and 0 <= value < math.inf):
            raise ValueError(f"{name}: must be finite and ≥ 0, got {value!r}")
    if not (isinstance(scenario.intrinsics_error, (int, float))
            and abs(scenario.intrinsics_error) < 0.5):
        raise ValueError(f"intrinsics_error: must be in (−0.5, 0.5), got "
                         f"{scenario.intrinsics_error!r}")
    if (len(scenario.image_size) != 2
            or not all(isinstance(v, int) and v > 0 for v in scenario.image_size)):
        raise ValueError(f"image_size: expected [width, height], got {scenario.image_size!r}")
    q = np.asarray(scenario.q_initial, dtype=float)
    if q.shape != (6,) or not np.all(np.isfinite(q)):
        raise ValueError(f"q_initial: expected 6 finite angles, got {scenario.q_initial!r}")
    X_WO = check_finite_pose("X_WO", scenario.X_WO)
    X_CdO = check_finite_pose("X_CO_desired", scenario.X_CO_desired)
    config = _camera_config(scenario)
    check_points_visible("X_CO_desired", X_CdO.GetAsMatrix4(), TARGET_POINTS_O,
                         CameraModelFromConfig(config))
    return _Resolved(q, X_WO, X_CdO, config)


def teach(scenario, r=None):
    """The desired configuration and image (``_arm_teach.teach``): q* by inverse
    kinematics, then s*, Z* rendered and detected there (or projected, for
    ``desired_features: model``). Returns a dict with q_desired, s_star, Z_star,
    initial_depths, X_CdO_estimated; raises ValueError naming the field at fault."""
    return _arm_teach.teach(scenario, r or validate(scenario))


def build(scenario, *, taught=None, meshcat=None):
    """Returns (Diagram, info dict) of ``scenario``'s closed loop.

    Exported outputs: ``camera_twist``, ``status``, ``error``, ``features``,
    ``desired_features``, ``condition_number``, ``X_CO`` (from the arm's q),
    ``image_points`` (= features), ``depths``, ``visibility``, ``q`` (measured),
    ``velocity_command``, ``manipulability``, ``X_WC`` (the camera in the world).

    Args:
        scenario: a Scenario.
        taught: a ``teach(scenario)`` result to reuse (it renders once more
            otherwise).
        meshcat: a ``pydrake.geometry.Meshcat`` to draw the scene, the camera's
            path and its frustum in, or None.
    """
    r = validate(scenario)
    taught = taught or teach(scenario, r)
    camera = model_camera(r.camera_config, scenario.intrinsics_error)
    builder = DiagramBuilder()
    station = AddArmStation(
        builder, X_WO=r.X_WO, q_initial=r.q_initial, dynamics=scenario.dynamics,
        time_step=scenario.time_step, pd_gains=scenario.pd_gains)
    sensor, detector = add_camera_and_detector(builder, station, r.camera_config, camera)
    scheme = ARM_SCHEMES[scenario.scheme](builder, scenario, r, taught, detector)
    controller = add_controller(builder, scenario, scheme,
                                detector.GetOutputPort("visibility"))
    mapper = builder.AddNamedSystem("mapper", JointSpaceMapper(
        plant=station.plant, camera_frame=station.camera_frame,
        model_instance=station.arm, damping=scenario.damping,
        singular_threshold=scenario.singular_threshold,
        position_limit_time_constant=scenario.position_limit_time_constant))
    builder.Connect(controller.GetOutputPort("camera_twist"),
                    mapper.GetInputPort("camera_twist"))
    # The mapper sees q sampled at the control ticks (the twist changes only there
    # too), so q̇ is computed once per period and held, as a robot controller
    # receiving joint velocities at the camera rate would hold it.
    sampled_q = builder.AddNamedSystem("sampled_position", ZeroOrderHold(
        scenario.period, station.plant.num_positions(station.arm)))
    builder.Connect(station.position, sampled_q.get_input_port())
    builder.Connect(sampled_q.get_output_port(), mapper.GetInputPort("position"))
    builder.Connect(mapper.GetOutputPort("velocity_command"), station.velocity_command)
    pose = builder.AddNamedSystem("X_CO", FramePoseFromPositions(
        plant=station.plant, model_instance=station.arm, frame_A=station.camera_frame,
        frame_B=station.plate_frame, output_name="X_CO"))
    builder.Connect(station.position, pose.get_input_port())
    if meshcat is not None:
        _add_meshcat(builder, station, sensor, CameraModelFromConfig(r.camera_config),
                     meshcat, scenario.period)

    for name in ("camera_twist", "status", "error"):
        builder.ExportOutput(controller.GetOutputPort(name), name)
    builder.ExportOutput(scheme.features, "features")
    builder.ExportOutput(scheme.desired_features, "desired_features")
    builder.ExportOutput(scheme.condition_number, "condition_number")
    for name, port in scheme.extra_outputs.items():
        builder.ExportOutput(port, name)
    builder.ExportOutput(pose.GetOutputPort("X_CO"), "X_CO")
    for name, exported in (("features", "image_points"), ("depths", "depths"),
                           ("visibility", "visibility")):
        builder.ExportOutput(detector.GetOutputPort(name), exported)
    builder.ExportOutput(station.position, "q")
    for name in ("velocity_command", "manipulability"):
        builder.ExportOutput(mapper.GetOutputPort(name), name)
    builder.ExportOutput(sensor.GetOutputPort("body_pose_in_world"), "X_WC")
    diagram = builder.Build()
    diagram.set_name(f"arm_ibvs_{scenario.interaction}_{scenario.dynamics}")
    info = dict(taught, camera=camera, X_CdO=r.X_CdO, X_WO=r.X_WO)
    return diagram, info


def _add_meshcat(builder, station, sensor, camera, meshcat, period):
    from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams

    from drake_vs.systems.camera_path_visualizer import CameraPathVisualizer

    MeshcatVisualizer.AddToBuilder(builder, station.scene_graph, meshcat,
                                   MeshcatVisualizerParams(publish_period=period))
    # Magenta: the arm's links are orange.
    CameraPathVisualizer.AddToBuilder(builder, meshcat,
                                      sensor.GetOutputPort("body_pose_in_world"),
                                      camera, period=period, color=CAMERA_PATH_COLOR,
                                      tube_radius=0.003)


def pose_error(X_CO, X_CdO):
    """(translation error [m], rotation error [rad]) between two RigidTransforms."""
    dX = X_CO.inverse().multiply(X_CdO)
    angle = float(np.linalg.norm(theta_u_from_rotation(dX.rotation().matrix())))
    return float(np.linalg.norm(X_CO.translation() - X_CdO.translation())), angle


def simulate(scenario, built=None, **run_options):
    """Runs the loop period by period (``run_servo_loop``; ``run_options`` go
    there). Returns (Trace, summary); the summary's pose error compares the
    plant's final X_CO (from its q) with X_CO_desired. ``built`` is an optional
    (diagram, info) pair from ``build``."""
    diagram, info = built or build(scenario)
    depth_limit = scenario.divergence_depth_ratio * max(
        info["Z_star"].max(), info["initial_depths"].max())
    camera = info["camera"]
    trace, outcome = run_servo_loop(
        diagram, period=scenario.period, max_steps=scenario.max_steps, camera=camera,
        depth_limit=depth_limit,
        desired_pixels=camera.normalized_to_pixel(info["s_star"].reshape(-1, 2)),
        **run_options)
    pose = diagram.GetSubsystemByName("X_CO")
    X_CO_final = pose.CalcPose([trace[f"q{i}"][-1] for i in range(1, 7)])
    dp, dtheta = pose_error(X_CO_final, info["X_CdO"])
    e_norm = trace["e_norm"]
    summary = {
        "diagram": scenario.diagram, "interaction": scenario.interaction,
        "dynamics": scenario.dynamics, "depth": scenario.depth,
        "desired_features": scenario.desired_features,
        "intrinsics_error": scenario.intrinsics_error,
        "status": outcome, "steps": len(trace), "final_time": float(trace["t"][-1]),
        "initial_error": float(e_norm[0]), "final_error": float(e_norm[-1]),
        "final_pixel_error_rms": float(trace["pixel_error_rms"][-1]),
        "final_pose_error_mm": 1e3 * dp,
        "final_pose_error_deg": math.degrees(dtheta),
        "q_final": [float(trace[f"q{i}"][-1]) for i in range(1, 7)],
        "q_desired": (None if info["q_desired"] is None
                      else [float(v) for v in info["q_desired"]]),
    }
    return trace, summary


def run(scenario, out_dir, *, meshcat=False):
    """Simulates ``scenario`` and writes trace.csv, summary.json, plots.png and
    meshcat.html (a recording that plays offline) into ``out_dir``; with
    ``meshcat=True`` the scene is also served live while it runs. Returns the
    summary."""
    from drake_vs.diagrams._arm_report import run_and_report

    return run_and_report(scenario, out_dir, live=meshcat)
