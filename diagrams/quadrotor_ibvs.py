"""A quadrotor servoing over a landing pad with its downward camera (34.10, [71]):
image-based visual servoing on the pad's four disks, de-rotated by the IMU's roll
and pitch (``derotation: true``) or on the raw image (``false``, the naive loop),
commanding the inner loop's velocity and yaw-rate reference.

rendered body camera → FeatureDetector → DerotatedPoints (a level virtual
camera) → IBVS with L̂'s (v, ω_z) columns (the vehicle cannot roll or pitch at
will: that is the inner loop's) → VelocityReferenceFromTwist →
QuadrotorVelocityController (LQR about hover) → rotors → the MultibodyPlant.
"""

import dataclasses
import math

import numpy as np
from pydrake.common.schema import Transform
from pydrake.common.value import AbstractValue
from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Rgba
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource
from pydrake.systems.sensors import CameraConfig

from drake_vs.checks import check_integer, check_range, check_shape, check_transform
from drake_vs.loops import (
    AddDiskCamera,
    BuiltLoop,
    ExportLoopOutputs,
    Measurements,
    RunResult,
    ServoSettings,
    add_servo_law,
    check_points_visible,
    depth_limit,
    run_and_write,
    run_built_loop,
    summarize_run,
)
from drake_vs.loops.law_configs import Lqg
from drake_vs.loops.quadrotor_parts import (
    AddWind,
    add_translation_yaw_ibvs,
    hover_error,
    teach_hover_goal,
)
from drake_vs.loops.scene_checks import check_fov_y_deg, check_image_size
from drake_vs.loops.scheme_configs import IbvsPoints
from drake_vs.loops.target_configs import Fixed
from drake_vs.loops.target_motion import final_X_CO
from drake_vs.loops.tracking_configs import NoCompensation
from drake_vs.scenes.arm import TARGET_POINTS_O
from drake_vs.scenes.quadrotor import AddQuadrotor, QuadrotorParams
from drake_vs.scenes.quadrotor_control import AddQuadrotorVelocityController
from drake_vs.scenes.rgbd_camera import CameraModelFromConfig, frame_camera_config
from drake_vs.spatial import pose_error
from drake_vs.systems import (
    CameraPathVisualizer,
    DerotatedPoints,
    ImuAttitude,
    RelativePose,
    VelocityReferenceFromTwist,
)

CAMERA_PATH_COLOR = Rgba(1.0, 0.0, 1.0, 1.0)
# The pad is the target plate on the floor, face up; the goal camera height.
_PAD = RigidTransform([0.0, 0.0, 0.005])


@dataclasses.dataclass
class Scenario(ServoSettings):
    """A quadrotor scenario (see diagrams/quadrotor_*.yaml).

    ``params`` is the vehicle (QuadrotorParams). The goal is the camera
    ``hover_height`` [m] above the pad's centre, level, at yaw ``yaw_deg``;
    ``X_WB_initial`` the body's start (the pad must be in the image there,
    checked). ``derotation``: the de-rotated loop (true) or the naive one.
    ``imu_noise_deg`` (σ, one draw a period, ``imu_seed``) and ``imu_bias_deg``
    (roll, pitch, yaw) corrupt the attitude the outer loop uses;
    ``wind_force`` [N] (3, world) pushes the body. The scheme is IBVS on the
    pad's points (``!IbvsPoints {}`` with L̂ at the measured depths), its L̂
    restricted to (v, ω_z).
    """

    diagram: str = "quadrotor"
    gain: float = 0.8
    period: float = 1.0 / 30.0
    max_steps: int = 600
    stop_error: float = 1e-4
    divergence_depth_ratio: float = 5.0
    params: QuadrotorParams = dataclasses.field(default_factory=QuadrotorParams)
    image_size: list[int] = dataclasses.field(default_factory=lambda: [320, 240])
    fov_y_deg: float = 60.0
    camera_tilt_deg: float = 0.0
    hover_height: float = 1.0
    yaw_deg: float = 0.0
    X_WB_initial: Transform = dataclasses.field(
        default_factory=lambda: Transform(RigidTransform([0.0, 0.0, 1.5])))
    derotation: bool = True
    imu_noise_deg: float = 0.0
    imu_bias_deg: list[float] = dataclasses.field(default_factory=lambda: [0.0] * 3)
    imu_seed: int = 0
    wind_force: list[float] = dataclasses.field(default_factory=lambda: [0.0] * 3)


load_scenario = Scenario.Load  # (*, filename=None, data=None) -> Scenario


@dataclasses.dataclass
class Setup:
    """The scenario resolved for the build."""

    X_WB_initial: RigidTransform
    X_WCd: RigidTransform
    camera_config: CameraConfig
    camera: object
    R_BC: np.ndarray


def _camera_config(scenario):
    return frame_camera_config(name="down", image_size=scenario.image_size,
                               fov_y_deg=scenario.fov_y_deg,
                               base_frame="quadrotor::camera_optical", z_far=10.0)


def _camera_on_body(scenario):
    """X_BC of the camera (the model's mount and the scenario's tilt)."""
    builder = DiagramBuilder()
    quadrotor = AddQuadrotor(builder, params=scenario.params,
                             camera_tilt=math.radians(scenario.camera_tilt_deg))
    context = quadrotor.plant.CreateDefaultContext()
    return quadrotor.camera_frame.CalcPose(context, quadrotor.body.body_frame())


def resolve(scenario):
    """Checks every field once; raises ValueError naming the first bad one."""
    scenario.ValidateServoSettings("quadrotor")
    if not isinstance(scenario.scheme, IbvsPoints) or scenario.scheme.interaction != \
            "current" or scenario.scheme.depth != "measured" or \
            scenario.scheme.planned_duration > 0:
        raise ValueError("scheme: the quadrotor servoes with !IbvsPoints {} (L̂ at the "
                         "measured depths, restricted to (v, ω_z))")
    if isinstance(scenario.law, Lqg):
        raise ValueError("law: the quadrotor's law is !Proportional {}")
    if not isinstance(scenario.target, Fixed) or not isinstance(
            scenario.tracking, NoCompensation):
        raise ValueError("target: the pad does not move in the quadrotor scenarios")
    scenario.params.Validate("params")
    check_fov_y_deg("fov_y_deg", scenario.fov_y_deg)
    if len(scenario.image_size) != 2:
        raise ValueError(f"image_size: expected [width, height], got {scenario.image_size!r}")
    check_image_size("image_size", *scenario.image_size, sides=("[0]", "[1]"))
    check_range("camera_tilt_deg", scenario.camera_tilt_deg, at_least=-45.0,
                at_most=45.0, unit="°")
    check_range("hover_height", scenario.hover_height, at_least=0.3, at_most=5.0,
                unit=" m")
    check_range("yaw_deg", scenario.yaw_deg, at_least=-180.0, at_most=180.0, unit="°")
    check_range("imu_noise_deg", scenario.imu_noise_deg, at_least=0.0, at_most=10.0,
                unit="°")
    check_shape("imu_bias_deg", scenario.imu_bias_deg, (3,))
    for i, bias in enumerate(scenario.imu_bias_deg):
        check_range(f"imu_bias_deg[{i}]", bias, at_least=-10.0, at_most=10.0, unit="°")
    check_integer("imu_seed", scenario.imu_seed, minimum=0, maximum=2**63 - 1)
    check_shape("wind_force", scenario.wind_force, (3,))
    X_WB = check_transform("X_WB_initial", scenario.X_WB_initial)
    X_BC = _camera_on_body(scenario)
    config = _camera_config(scenario)
    camera = CameraModelFromConfig(config)
    X_WCd = RigidTransform(RollPitchYaw(0.0, 0.0, math.radians(scenario.yaw_deg)),
                           [0.0, 0.0, _PAD.translation()[2] + scenario.hover_height]
                           ).multiply(RigidTransform(X_BC.rotation()))
    check_points_visible("X_WB_initial", X_WB.multiply(X_BC).InvertAndCompose(
        _PAD).GetAsMatrix4(), TARGET_POINTS_O, camera)
    check_points_visible("hover_height", X_WCd.InvertAndCompose(_PAD).GetAsMatrix4(),
                         TARGET_POINTS_O, camera)
    return Setup(X_WB, X_WCd, config, camera, X_BC.rotation().matrix())


def build(scenario, *, meshcat=None):
    """Returns the BuiltLoop of ``scenario``; the diagram exports
    ExportLoopOutputs' outputs (``image_points`` the raw image, ``features`` the
    de-rotated or raw ones, ``X_CO`` the pad in the true camera frame) and
    ``tilt_deg``, ``velocity_reference``."""
    setup = resolve(scenario)
    builder = DiagramBuilder()
    quadrotor = AddQuadrotor(builder, params=scenario.params,
                             X_WB_initial=setup.X_WB_initial, X_WO=_PAD,
                             camera_tilt=math.radians(scenario.camera_tilt_deg))
    X_BC = _camera_on_body(scenario)
    X_CO_initial = setup.X_WB_initial.multiply(X_BC).InvertAndCompose(_PAD)
    goal = teach_hover_goal(
        params=scenario.params, camera_tilt=math.radians(scenario.camera_tilt_deg),
        camera_config=setup.camera_config, camera=setup.camera, X_WO=_PAD,
        X_WCd=setup.X_WCd, X_BC=X_BC, X_CO_initial=X_CO_initial, p_OP=TARGET_POINTS_O)
    sensor, _, measurements = AddDiskCamera(
        builder, config=setup.camera_config, camera=setup.camera,
        plant=quadrotor.plant, scene_graph=quadrotor.scene_graph)
    imu = builder.AddNamedSystem("imu", ImuAttitude(
        num_states=quadrotor.state.size(), period=scenario.period,
        bias=np.radians(scenario.imu_bias_deg),
        noise_std=math.radians(scenario.imu_noise_deg), seed=scenario.imu_seed))
    builder.Connect(quadrotor.state, imu.GetInputPort("state"))
    servoed = measurements
    if scenario.derotation:
        derotated = builder.AddNamedSystem("derotation", DerotatedPoints(
            num_points=len(TARGET_POINTS_O), R_BC=setup.R_BC))
        for name, port in (("features", measurements.features),
                           ("depths", measurements.depths),
                           ("attitude", imu.GetOutputPort("attitude"))):
            builder.Connect(port, derotated.GetInputPort(name))
        servoed = Measurements(features=derotated.GetOutputPort("features"),
                               depths=derotated.GetOutputPort("depths"),
                               visibility=measurements.visibility)
    scheme = add_translation_yaw_ibvs(builder, goal, servoed)
    law = add_servo_law(builder, scheme, scenario, setup.camera)
    reference = builder.AddNamedSystem("velocity_reference", VelocityReferenceFromTwist(
        R_BC=setup.R_BC, derotated=scenario.derotation))
    builder.Connect(law.GetOutputPort("camera_twist"), reference.GetInputPort("camera_twist"))
    builder.Connect(imu.GetOutputPort("attitude"), reference.GetInputPort("attitude"))
    controller = AddQuadrotorVelocityController(builder, quadrotor)
    builder.Connect(reference.GetOutputPort("velocity_reference"),
                    controller.GetInputPort("velocity_reference"))
    AddWind(builder, quadrotor, scenario.wind_force)
    X_WC = sensor.GetOutputPort("body_pose_in_world")
    X_CO = builder.AddNamedSystem("X_CO", RelativePose(output_name="X_CO"))
    builder.Connect(X_WC, X_CO.GetInputPort("X_WA"))
    builder.Connect(builder.AddNamedSystem("pad_pose", ConstantValueSource(
        AbstractValue.Make(_PAD))).get_output_port(), X_CO.GetInputPort("X_WB"))
    scheme.commanded_twist = law.GetOutputPort("camera_twist")
    ExportLoopOutputs(
        builder, scheme=scheme, law=law, measurements=measurements,
        X_CO=X_CO.GetOutputPort("X_CO"), X_WC=X_WC,
        command_scale=builder.AddNamedSystem(
            "command_scale", ConstantVectorSource([1.0])).get_output_port(),
        extra={"tilt_deg": imu.GetOutputPort("tilt_deg"),
               "velocity_reference": reference.GetOutputPort("velocity_reference")})
    view = None
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, quadrotor.scene_graph, meshcat,
                                       MeshcatVisualizerParams(publish_period=scenario.period))
        CameraPathVisualizer.AddToBuilder(builder, meshcat, X_WC, setup.camera,
                                          period=scenario.period, color=CAMERA_PATH_COLOR,
                                          tube_radius=0.004, path_redraw_period=0.5,
                                          frustum_depth=0.15)
        start = setup.X_WB_initial.translation()
        view = (0.5 * start + np.array([1.5, -2.0, 1.0]), 0.5 * start)
    diagram = builder.Build()
    diagram.set_name(f"quadrotor_{'derotated' if scenario.derotation else 'naive'}")
    return BuiltLoop(diagram=diagram, setup=setup, goal=goal,
                     X_CdO=setup.X_WCd.InvertAndCompose(_PAD), camera=setup.camera,
                     depth_limit=depth_limit(scenario, goal.Z_star, goal.Z_initial),
                     title=f"quadrotor IBVS ({'de-rotated' if scenario.derotation else 'raw'})",
                     view=view)


def simulate(scenario, *, built=None, simulator_hook=None, stop_when_lost=True):
    """Runs the loop period by period (``run_servo_loop``). Returns a RunResult;
    the summary adds the camera's final pose error from the goal, the vehicle's
    own (the camera centre's position and the body's yaw, which a steady tilt
    does not enter), the peak tilt and peak pixel error."""
    built = built or build(scenario)
    run = run_built_loop(built, scenario, simulator_hook=simulator_hook,
                         stop_when_lost=stop_when_lost)
    trace = run.trace
    dp = dtheta = position = yaw = math.nan
    if len(trace):
        X_CO = final_X_CO(built.diagram, trace, None)
        dp, dtheta = pose_error(X_CO, built.X_CdO.GetAsMatrix4())
        position, yaw = hover_error(X_CO, built.X_CdO.GetAsMatrix4(), built.setup.R_BC)
    summary = {
        **summarize_run(run, scenario), "derotation": scenario.derotation,
        "final_pose_error_mm": 1e3 * float(dp),
        "final_pose_error_deg": math.degrees(float(dtheta)),
        "final_position_error_mm": 1e3 * position,
        "final_yaw_error_deg": math.degrees(yaw),
        "peak_tilt_deg": float(np.max(trace["tilt_deg"])) if len(trace) else math.nan,
        "peak_pixel_error_rms": (float(np.nanmax(trace["pixel_error_rms"]))
                                 if len(trace) else math.nan),
    }
    return RunResult(trace, summary)


def run(scenario, out_dir, *, meshcat=False):
    """Simulates ``scenario`` and writes trace.csv, summary.json, plots.png and
    meshcat.html into ``out_dir``. Returns the summary."""
    return run_and_write(scenario, out_dir, build=build, simulate=simulate, live=meshcat)
