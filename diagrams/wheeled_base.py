"""The non-holonomic wheeled base of 34.10 as a closed visual-servo loop: the base
brings its mast camera to ``goal_distance`` in front of a vertical target plate,
on its axis and looking at it, from the plate's disks seen in rendered images.

rendered mast camera (RgbdSensor on ``wheeled_base::camera``) → FeatureDetector
of the plate's disks → PoseEstimator (PnP: X̂_CO, ``valid``) →
WheeledBaseServoLaw (``base_law``) → UnicycleBase (x, y, θ, q_pan; the kinematic
unicycle with its wheel-speed limits) → its geometry and camera in the
SceneGraph.

The scene: the plate stands vertical, its centre at the mast height h above the
world origin, its front face +Z_O along −x_W (facing the base's start region,
x < 0), +X_O along −y_W and +Y_O up but for a turn of ``PLATE_ROLL`` about
+Z_O (see there). The goal camera pose X_WC* is at
(−goal_distance, 0, h), looking along +x_W (the plate centred, facing it). The
base's goal (for the polar law) is the pose that puts the camera there with the
pan at 0: θ* = 0, p_B* = (−goal_distance − d, 0).

``base_law``:

* "polar": PBVS of the base pose from the visual estimate: X̂_WC = X_WO X̂_CO⁻¹,
  θ = φ − q_pan (the pan from the encoder), the base pose against the base goal
  as (ρ, α, β) → ``polar_law`` (v, ω). The law is discontinuous at the goal:
  Brockett's condition rules out any continuous time-invariant feedback that
  stabilises the unicycle at a pose (drake_vs.control.unicycle). Keeping the
  target in view is the pan joint's secondary task, q̇_pan = −ω − k_pan · b (b
  the plate's bearing in the image; ``pan_gain`` = k_pan; 0 holds the pan at 0,
  and then the camera turns with the base and may lose the plate). Within
  ``park_radius`` of its goal position the base turns in place (α, the
  bearing of a goal millimetres away, is then PnP noise) and the pan servoes
  the camera heading. From the sideways start it manoeuvres: it backs away
  turning (θ up to ≈ 130°, the pan ≈ −150°: the pan joint has no limit here)
  and comes back along the axis.
* "redundancy": the camera's planar pose error (x_C − x_C*, y_C − y_C*, φ − φ*)
  from the estimate → ``redundancy_law`` (v, ω, q̇_pan) = −λ J⁻¹ e (λ =
  ``gain``): with the pan axis ``pan_offset`` = d ≠ 0 ahead of the axle the
  camera is a holonomic planar camera; its configuration is controlled fully,
  the base's heading is not.

The command is zero whenever PnP is not valid (a disk lost): the law reports
FEATURES_LOST and the run ends ``features_lost``. The run ends ``converged``
when the estimated camera position error is below ``stop_error`` [m] and its
heading error below ``stop_heading_deg`` (5 mm and 0.5° by default: the
PnP estimate is within a few mm and ~0.2° of the truth here, so the true camera
ends within 1 cm and 1°).

What the runner records: ``error`` is (e_x [m], e_y [m], e_φ [rad]) (e_norm
mixes the two units: read the summary's ``final_position_error`` and
``final_heading_error_deg``, which are the TRUE camera's, from the base state),
``camera_twist`` the camera twist in C that the command gives, ``X_CO`` the
true plate pose, ``base_pose`` (x, y, θ, q_pan) the base state at the sample
(the law's sampled copy; the trace's ``base_x``, ``base_y``, ``base_theta``,
``base_pan``: the base's path), and
``image_points``/``depths`` the four detected disks.
"""

import dataclasses
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import (MakeRenderEngineVtk, MeshcatVisualizer,
                              MeshcatVisualizerParams, RenderEngineVtkParams, Rgba,
                              SceneGraph)
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource
from pydrake.systems.sensors import CameraConfig

from drake_vs.checks import check_shape
from drake_vs.control.status import ServoStatus
from drake_vs.control.unicycle import wrap_angle
from drake_vs.control.wheeled_base import planar_camera_pose
from drake_vs.loops import (
    AddDiskCamera,
    BuiltLoop,
    ExportLoopOutputs,
    Goal,
    RunResult,
    check_points_visible,
    depth_limit,
    run_and_write,
    run_built_loop,
    summarize_run,
)
from drake_vs.loops.ports import SchemePorts
from drake_vs.loops.wheeled_base_settings import MAX_START_DISTANCE, WheeledBaseSettings
from drake_vs.scenes.arm import TARGET_POINTS_O
from drake_vs.scenes.arm_station import RENDERER_NAME
from drake_vs.scenes.moving_target import AddMovingTarget
from drake_vs.scenes.rgbd_camera import CameraModelFromConfig, frame_camera_config
from drake_vs.scenes.wheeled_base import AddWheeledBaseGeometryFor
from drake_vs.systems import CameraPathVisualizer, PoseEstimator, RelativePose
from drake_vs.systems.unicycle_base import UnicycleBase
from drake_vs.systems.wheeled_base_laws import CommandScale, WheeledBaseServoLaw

CAMERA_PATH_COLOR = Rgba(1.0, 0.0, 1.0, 1.0)
# The plate is turned by this [rad] in its own plane (about +Z_O): seen from the
# mast height, the square of disks then never images as a mirror-symmetric
# trapezoid, for which OpenCV's IPPE returns NaN and PnP (auto, an exactly
# planar model: IPPE only) fails NOT_CONVERGED.
PLATE_ROLL = 0.1


@dataclasses.dataclass
class Scenario(WheeledBaseSettings):
    """A wheeled-base scenario (see diagrams/wheeled_base_*.yaml, the module
    docstring for the scene and the laws, ``WheeledBaseSettings`` for the
    fields)."""


load_scenario = Scenario.Load  # (*, filename=None, data=None) -> Scenario


@dataclasses.dataclass
class Setup:
    """The scenario resolved for the build: validated, poses as RigidTransforms."""

    initial_state: np.ndarray  # (x, y, θ, q_pan) of the base.
    X_WO: RigidTransform
    X_WCd: RigidTransform
    X_CO_initial: RigidTransform
    X_CdO: RigidTransform
    polar_gains: tuple
    camera_config: CameraConfig
    camera: object  # The PinholeCamera of the rendered camera.


def _camera_config(scenario):
    return frame_camera_config(name="mast", image_size=scenario.image_size,
                               fov_y_deg=scenario.fov_y_deg,
                               base_frame="wheeled_base::camera", z_far=10.0)


def _base(scenario, initial_state=(0.0, 0.0, 0.0, 0.0)):
    return UnicycleBase(
        period=scenario.period, wheel_radius=scenario.wheel_radius,
        axle_width=scenario.axle_width, pan_offset=scenario.pan_offset,
        mast_height=scenario.mast_height, initial_state=initial_state,
        max_wheel_speed=scenario.max_wheel_speed, max_pan_rate=scenario.max_pan_rate)


def _state_for_camera(x, y, heading, d):
    """The base state (pan 0) that puts the camera at (x, y) with ``heading``."""
    return np.array([x - d * math.cos(heading), y - d * math.sin(heading), heading, 0.0])


def resolve(scenario):
    """Checks every field once; raises ValueError naming the first bad one."""
    gains = scenario.ValidateWheeledBaseSettings()
    d = scenario.pan_offset
    x0, y0, heading0 = check_shape("initial_camera", scenario.initial_camera, (3,))
    h = scenario.mast_height
    X_WO = RigidTransform(RollPitchYaw(np.radians([90.0, 0.0, -90.0])).ToRotationMatrix()
                          .multiply(RotationMatrix.MakeZRotation(PLATE_ROLL)),
                          [0.0, 0.0, h])
    base = _base(scenario)
    X_WCd = base.CalcCameraPose(_state_for_camera(-scenario.goal_distance, 0.0, 0.0, d))
    initial_state = _state_for_camera(x0, y0, math.radians(heading0), d)
    X_WC0 = base.CalcCameraPose(initial_state)
    config = _camera_config(scenario)
    camera = CameraModelFromConfig(config)
    X_CdO = X_WCd.InvertAndCompose(X_WO)
    check_points_visible("goal_distance", X_CdO.GetAsMatrix4(), TARGET_POINTS_O, camera)
    X_CO = X_WC0.InvertAndCompose(X_WO)
    distance = float(np.linalg.norm(X_CO.translation()))
    if distance > MAX_START_DISTANCE:
        raise ValueError(f"initial_camera: the plate is {distance:.3g} m away, more "
                         f"than {MAX_START_DISTANCE:g} m")
    # The disks are on the plate's front face (+Z_O, along −x_W).
    if not X_CO.rotation().matrix()[:, 2] @ -X_CO.translation() > 0.0:
        raise ValueError("initial_camera: the camera is behind the plate (x ≥ 0): "
                         "its disks, on the front face, cannot be seen")
    check_points_visible("initial_camera", X_CO.GetAsMatrix4(), TARGET_POINTS_O, camera)
    return Setup(initial_state, X_WO, X_WCd, X_CO, X_CdO, gains, config, camera)


def build(scenario, *, meshcat=None):
    """Returns the BuiltLoop of ``scenario``.

    The diagram exports ExportLoopOutputs' outputs (``error`` the camera's
    planar pose error, ``X_CO`` the true plate pose) and ``base_pose`` (x, y,
    θ, q_pan at the sample), ``base_state`` (the base's own output),
    ``command`` (the law's (v, ω, q̇_pan)), ``applied_command``,
    ``polar`` ((ρ, α, β)) and ``estimated_X_CO``.

    Args:
        scenario: a Scenario.
        meshcat: a ``pydrake.geometry.Meshcat`` to draw the scene and the camera's
            path in, or None.
    """
    setup = resolve(scenario)
    goal = Goal.FromModel(TARGET_POINTS_O, setup.X_CdO, setup.X_CO_initial)
    builder = DiagramBuilder()
    scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
    scene_graph.AddRenderer(RENDERER_NAME, MakeRenderEngineVtk(RenderEngineVtkParams()))
    base = builder.AddNamedSystem("base", _base(scenario, setup.initial_state))
    geometry = AddWheeledBaseGeometryFor(builder, scene_graph=scene_graph, base=base)
    plate = builder.AddNamedSystem("plate_pose", ConstantValueSource(
        AbstractValue.Make(setup.X_WO)))
    AddMovingTarget(builder, scene_graph=scene_graph, X_WO=plate.get_output_port(),
                    name="plate")
    _, _, measurements = AddDiskCamera(
        builder, config=setup.camera_config, camera=setup.camera,
        plant=geometry.camera_plant, scene_graph=scene_graph)
    estimator = builder.AddNamedSystem("pose_estimator",
                                       PoseEstimator(p_OP=TARGET_POINTS_O))
    builder.Connect(measurements.features, estimator.GetInputPort("features"))
    builder.Connect(measurements.visibility, estimator.GetInputPort("visibility"))
    law = builder.AddNamedSystem("law", WheeledBaseServoLaw(
        law=scenario.base_law, X_WO=setup.X_WO, X_WCd=setup.X_WCd,
        pan_offset=scenario.pan_offset, period=scenario.period, gain=scenario.gain,
        polar_gains=setup.polar_gains,
        pan_gain=scenario.pan_gain if scenario.base_law == "polar" else 0.0,
        park_radius=scenario.park_radius, wheel_radius=scenario.wheel_radius,
        axle_width=scenario.axle_width, max_wheel_speed=scenario.max_wheel_speed,
        max_pan_rate=scenario.max_pan_rate,
        stop_position=scenario.stop_error,
        stop_heading=math.radians(scenario.stop_heading_deg)))
    builder.Connect(estimator.GetOutputPort("X_CO"), law.GetInputPort("X_CO"))
    builder.Connect(estimator.GetOutputPort("valid"), law.GetInputPort("valid"))
    builder.Connect(base.GetOutputPort("state"), law.GetInputPort("base_state"))
    builder.Connect(law.GetOutputPort("command"), base.get_command_input_port())
    scale = builder.AddNamedSystem("command_scale", CommandScale())
    builder.Connect(law.GetOutputPort("command"), scale.GetInputPort("command"))
    builder.Connect(base.GetOutputPort("applied_command"),
                    scale.GetInputPort("applied_command"))
    true_pose = builder.AddNamedSystem("true_X_CO", RelativePose(
        input_names=("X_WC", "X_WO"), output_name="X_CO"))
    X_WC = base.GetOutputPort("X_WC")
    builder.Connect(X_WC, true_pose.GetInputPort("X_WC"))
    builder.Connect(plate.get_output_port(), true_pose.GetInputPort("X_WO"))
    s_star = builder.AddNamedSystem("desired_features", ConstantVectorSource(goal.s_star))
    scheme = SchemePorts(features=measurements.features,
                         desired_features=s_star.get_output_port(),
                         error=law.GetOutputPort("error"),
                         visibility=estimator.GetOutputPort("valid"))
    ExportLoopOutputs(builder, scheme=scheme, law=law, measurements=measurements,
                      X_CO=true_pose.GetOutputPort("X_CO"), X_WC=X_WC,
                      command_scale=scale.GetOutputPort("command_scale"), extra={
                          "base_pose": law.GetOutputPort("sampled_base_state"),
                          "base_state": base.GetOutputPort("state"),
                          "command": law.GetOutputPort("command"),
                          "applied_command": base.GetOutputPort("applied_command"),
                          "polar": law.GetOutputPort("polar"),
                          "estimated_X_CO": estimator.GetOutputPort("X_CO")})
    view = None
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat,
                                       MeshcatVisualizerParams(publish_period=scenario.period))
        CameraPathVisualizer.AddToBuilder(
            builder, meshcat, X_WC, setup.camera, period=scenario.period,
            color=CAMERA_PATH_COLOR, tube_radius=0.003, path_redraw_period=0.5)
        view = (np.array([-1.0, 2.5, 2.5]), np.array([-0.8, 0.0, 0.3]))
    diagram = builder.Build()
    diagram.set_name(f"wheeled_base_{scenario.base_law}")
    return BuiltLoop(
        diagram=diagram, setup=setup, goal=goal, X_CdO=setup.X_CdO,
        camera=setup.camera, depth_limit=depth_limit(scenario, goal.Z_star,
                                                     goal.Z_initial),
        title=f"wheeled_base {scenario.base_law}", view=view)


def camera_pose_error(scenario, state):
    """(position error [m], heading error [deg]) of the TRUE camera of the base
    state (x, y, θ, q_pan) against the goal camera pose."""
    setup_goal = planar_camera_pose(_base(scenario).CalcCameraPose(
        _state_for_camera(-scenario.goal_distance, 0.0, 0.0, scenario.pan_offset)))
    x, y, phi = planar_camera_pose(_base(scenario).CalcCameraPose(np.asarray(state)))
    return (math.hypot(x - setup_goal[0], y - setup_goal[1]),
            abs(math.degrees(wrap_angle(phi - setup_goal[2]))))


def simulate(scenario, *, built=None, simulator_hook=None, stop_when_lost=True):
    """Runs the loop period by period (``run_servo_loop``). Returns a RunResult;
    its summary adds the base law, the final base state and the true camera's
    final position and heading errors against the goal."""
    run = run_built_loop(built or build(scenario), scenario,
                         simulator_hook=simulator_hook, stop_when_lost=stop_when_lost)
    trace = run.trace
    state = trace[["base_x", "base_y", "base_theta", "base_pan"]]
    if len(state):
        position_error, heading_error = camera_pose_error(scenario, state[-1])
        final_state = [float(v) for v in state[-1]]
    else:
        position_error = heading_error = math.nan
        final_state = [math.nan] * 4
    lost = int(np.sum(trace["status"] == ServoStatus.FEATURES_LOST)) if len(trace) else 0
    summary = {**summarize_run(run, scenario), "base_law": scenario.base_law,
               "final_base_state": final_state,
               "final_position_error": position_error,
               "final_heading_error_deg": heading_error, "lost_samples": lost}
    return RunResult(trace, summary)


def run(scenario, out_dir, *, meshcat=False):
    """Simulates ``scenario`` and writes trace.csv, summary.json, plots.png and
    meshcat.html into ``out_dir``; with ``meshcat=True`` the scene is also served
    live while it runs. Returns the summary."""
    return run_and_write(scenario, out_dir, build=build, simulate=simulate, live=meshcat)
