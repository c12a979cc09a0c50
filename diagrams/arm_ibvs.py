"""Kinematic eye-in-hand IBVS on the Viper 850 (no dynamics).

rendered wrist camera (RgbdSensor on ``link6`` at ``camera_optical``) →
FeatureDetector → InteractionMatrixEstimator → VisualServoController →
JointSpaceMapper (camera twist, q → q̇) → Integrator (q) →
MultibodyPositionToGeometryPose → SceneGraph (drake-facts §2c, pattern C).

The plant is not in the builder (kinematic only): its geometry poses come from q, and
the camera hangs on the SceneGraph frame of ``link6`` (drake-facts §2a). The desired
features are taught by showing: the arm is placed (by inverse kinematics) where the
camera sees the target at ``X_CO_desired``, the scene is rendered once and the disks
detected; s* and Z* are what the detector measured there.
"""

import dataclasses
import math

import numpy as np
from pydrake.common.schema import Transform
from pydrake.common.value import AbstractValue
from pydrake.geometry import MakeRenderEngineVtk, RenderEngineVtkParams, SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, Integrator
from pydrake.systems.rendering import MultibodyPositionToGeometryPose
from pydrake.systems.sensors import CameraConfig, RgbdSensor

from drake_vs.diagrams._scenario import (
    check_finite_pose,
    check_points_visible,
    check_positive_number,
    check_servo_fields,
    load_scenario_file,
)
from drake_vs.diagrams._servo_run import run_servo_loop
from drake_vs.features.points import project_points
from drake_vs.models import ConfigureParser
from drake_vs.scenes.arm import (
    TARGET_POINTS_O,
    VIPER850_Q_READY,
    AddFloor,
    AddTarget,
    AddViper850,
)
from drake_vs.scenes.rgbd_camera import CameraModelFromConfig
from drake_vs.spatial import rotation_from_theta_u, theta_u_from_rotation
from drake_vs.systems import (
    FeatureDetector,
    InteractionMatrixEstimator,
    JointSpaceMapper,
    VisualServoController,
)

_RENDERER = "vtk"


@dataclasses.dataclass
class Scenario:
    """An eye-in-hand IBVS scenario for the Viper 850 (see diagrams/arm_ibvs.yaml).

    ``X_WO`` is the target plate's pose in the world (the arm's base is the world
    origin), ``X_CO_desired`` the plate in the camera frame at the goal, ``q_initial``
    the arm's start [rad]. A run stops when ‖e‖ < stop_error (``converged``), after
    max_steps (``max_steps``), when a disk is lost (``features_lost``) or a depth
    exceeds divergence_depth_ratio × the largest initial or desired depth
    (``diverged``).
    """

    diagram: str = "arm_ibvs"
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
    damping: float = 0.0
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
                        depth=True, z_near=0.05, z_far=3.0, renderer_name=_RENDERER)


def validate(scenario):
    """Checks every field; raises ValueError naming the first bad one."""
    check_servo_fields(scenario, "arm_ibvs")
    check_positive_number("fov_y_deg", scenario.fov_y_deg)
    if not (isinstance(scenario.damping, (int, float)) and scenario.damping >= 0):
        raise ValueError(f"damping: must be ≥ 0, got {scenario.damping!r}")
    if (len(scenario.image_size) != 2
            or not all(isinstance(v, int) and v > 0 for v in scenario.image_size)):
        raise ValueError(f"image_size: expected [width, height], got {scenario.image_size!r}")
    q = np.asarray(scenario.q_initial, dtype=float)
    if q.shape != (6,) or not np.all(np.isfinite(q)):
        raise ValueError(f"q_initial: expected 6 finite angles, got {scenario.q_initial!r}")
    X_WO = check_finite_pose("X_WO", scenario.X_WO)
    X_CdO = check_finite_pose("X_CO_desired", scenario.X_CO_desired)
    config = _camera_config(scenario)
    camera = CameraModelFromConfig(config)
    check_points_visible("X_CO_desired", X_CdO.GetAsMatrix4(), TARGET_POINTS_O, camera)
    return _Resolved(q, X_WO, X_CdO, config)


class _Scene:
    """The arm, floor and plate in a MultibodyPlant registered with a SceneGraph that
    renders with VTK; the plant itself is kinematic (not added to a builder)."""

    def __init__(self, builder, X_WO):
        self.scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
        self.scene_graph.AddRenderer(_RENDERER, MakeRenderEngineVtk(RenderEngineVtkParams()))
        plant = self.plant = MultibodyPlant(0.0)
        plant.RegisterAsSourceForSceneGraph(self.scene_graph)
        parser = ConfigureParser(Parser(plant))
        self.arm = AddViper850(plant, parser)
        AddFloor(plant, parser)
        AddTarget(plant, parser, X_WO=X_WO)
        plant.Finalize()
        self.camera_frame = plant.GetFrameByName("camera_optical", self.arm)
        self.plate_frame = plant.GetFrameByName("plate")
        # MultibodyPositionToGeometryPose does not own the plant: the systems built
        # with it (JointSpaceMapper, CameraTargetPose) keep it alive in the diagram.
        self.to_pose = builder.AddNamedSystem(
            "to_geometry_pose", MultibodyPositionToGeometryPose(plant))
        builder.Connect(self.to_pose.get_output_port(),
                        self.scene_graph.get_source_pose_port(plant.get_source_id()))

    def add_camera(self, builder, config):
        body = self.camera_frame.body()
        color, depth = config.MakeCameras()
        sensor = builder.AddNamedSystem("rgbd_sensor_wrist", RgbdSensor(
            parent_id=self.plant.GetBodyFrameIdOrThrow(body.index()),
            X_PB=self.camera_frame.GetFixedPoseInBodyFrame(),
            color_camera=color, depth_camera=depth))
        builder.Connect(self.scene_graph.get_query_output_port(),
                        sensor.query_object_input_port())
        return sensor


class CameraTargetPose(LeafSystem):
    """q (the arm's positions) → X_CO, the plate in the camera frame (abstract
    RigidTransform), from a private plant context."""

    def __init__(self, plant, arm, camera_frame, plate_frame):
        super().__init__()
        self._plant, self._arm = plant, arm
        self._frames = (camera_frame, plate_frame)
        self._plant_context = plant.CreateDefaultContext()
        self._q = self.DeclareVectorInputPort("position", plant.num_positions(arm))
        self.DeclareAbstractOutputPort(
            "X_CO", lambda: AbstractValue.Make(RigidTransform()), self._Calc)

    def _Calc(self, context, output):
        output.set_value(self.CalcX_CO(self._q.Eval(context)))

    def CalcX_CO(self, q):
        self._plant.SetPositions(self._plant_context, self._arm, np.asarray(q, float))
        return self._plant.CalcRelativeTransform(self._plant_context, *self._frames)


def solve_camera_ik(plant, arm, camera_frame, plate_frame, X_CdO, q_guess,
                    *, iterations=100, tolerance=1e-12):
    """Newton iterations on q so that X_CO(q) = X_CdO. Returns q (6,).

    Raises:
        ValueError: if they do not converge (pose unreachable from ``q_guess``).
    """
    context = plant.CreateDefaultContext()
    q = np.array(q_guess, dtype=float)
    world = plant.world_frame()
    X_WO = plant.CalcRelativeTransform(context, world, plate_frame)  # Welded.
    X_WCd = X_WO.multiply(X_CdO.inverse())
    for _ in range(iterations):
        plant.SetPositions(context, arm, q)
        X_WC = plant.CalcRelativeTransform(context, world, camera_frame)
        # Error as a spatial displacement in world: [rotation vector; translation].
        R_err = X_WCd.rotation().multiply(X_WC.rotation().inverse())
        w = theta_u_from_rotation(R_err.matrix())
        p = X_WCd.translation() - X_WC.translation()
        err = np.concatenate([w, p])
        if err @ err < tolerance ** 2:
            return q
        J = plant.CalcJacobianSpatialVelocity(
            context, JacobianWrtVariable.kV, camera_frame, np.zeros(3), world, world)
        q = q + np.linalg.lstsq(J, err, rcond=None)[0]
    raise ValueError("X_CO_desired: inverse kinematics did not converge")


def _teach(r):
    """Renders and detects once at the desired configuration. Returns
    (q_desired, s*, Z*, detector outputs at q_initial)."""
    builder = DiagramBuilder()
    scene = _Scene(builder, r.X_WO)
    sensor = scene.add_camera(builder, r.camera_config)
    detector = builder.AddNamedSystem(
        "detector", FeatureDetector(camera=CameraModelFromConfig(r.camera_config)))
    builder.Connect(sensor.GetOutputPort("color_image"), detector.GetInputPort("color_image"))
    builder.Connect(sensor.GetOutputPort("depth_image_32f"),
                    detector.GetInputPort("depth_image_32f"))
    builder.ExportInput(scene.to_pose.get_input_port(), "q")
    for name in ("features", "visibility", "depths"):
        builder.ExportOutput(detector.GetOutputPort(name), name)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()

    def detect(q):
        diagram.get_input_port(0).FixValue(context, q)
        return {name: diagram.GetOutputPort(name).Eval(context).copy()
                for name in ("features", "visibility", "depths")}

    q_desired = solve_camera_ik(scene.plant, scene.arm, scene.camera_frame,
                                scene.plate_frame, r.X_CdO, r.q_initial)
    at_desired = detect(q_desired)
    if not np.all(at_desired["visibility"] == 1) or not np.all(at_desired["depths"] > 0):
        raise ValueError("X_CO_desired: the camera does not see (and range) all disks there")
    at_initial = detect(r.q_initial)
    if not np.all(at_initial["visibility"] == 1):
        raise ValueError(f"q_initial: disks not seen: visibility {at_initial['visibility']}")
    return q_desired, at_desired["features"], at_desired["depths"], at_initial


def build(scenario, *, taught=None):
    """Returns (Diagram, info dict) of ``scenario``'s closed loop.

    Exported outputs: ``camera_twist``, ``status``, ``error``, ``features``,
    ``desired_features``, ``condition_number``, ``X_CO`` (from q),
    ``image_points`` (= features), ``depths``, ``visibility``, ``q``,
    ``velocity_command``, ``manipulability``.
    """
    r = validate(scenario)
    q_desired, s_star, Z_star, at_initial = taught or _teach(r)
    camera = CameraModelFromConfig(r.camera_config)
    builder = DiagramBuilder()
    scene = _Scene(builder, r.X_WO)
    sensor = scene.add_camera(builder, r.camera_config)
    detector = builder.AddNamedSystem("detector", FeatureDetector(camera=camera))
    builder.Connect(sensor.GetOutputPort("color_image"), detector.GetInputPort("color_image"))
    builder.Connect(sensor.GetOutputPort("depth_image_32f"),
                    detector.GetInputPort("depth_image_32f"))
    n = detector.num_points
    estimator = builder.AddNamedSystem("interaction", InteractionMatrixEstimator(
        mode=scenario.interaction, desired_features=s_star, desired_depths=Z_star))
    builder.Connect(detector.GetOutputPort("features"), estimator.GetInputPort("features"))
    builder.Connect(detector.GetOutputPort("depths"), estimator.GetInputPort("depths"))
    desired = builder.AddNamedSystem("desired_features", ConstantVectorSource(s_star))
    controller = builder.AddNamedSystem("controller", VisualServoController(
        num_features=2 * n, gain=scenario.gain, period=scenario.period,
        num_visibility_flags=n, convergence_threshold=scenario.stop_error))
    builder.Connect(detector.GetOutputPort("features"), controller.GetInputPort("features"))
    builder.Connect(desired.get_output_port(), controller.GetInputPort("desired_features"))
    for name in ("interaction_matrix_pinv", "condition_number"):
        builder.Connect(estimator.GetOutputPort(name), controller.GetInputPort(name))
    builder.Connect(detector.GetOutputPort("visibility"), controller.GetInputPort("visibility"))
    mapper = builder.AddNamedSystem("mapper", JointSpaceMapper(
        plant=scene.plant, camera_frame=scene.camera_frame, model_instance=scene.arm,
        damping=scenario.damping))
    integrator = builder.AddNamedSystem("integrator", Integrator(r.q_initial))
    builder.Connect(controller.GetOutputPort("camera_twist"),
                    mapper.GetInputPort("camera_twist"))
    builder.Connect(integrator.get_output_port(), mapper.GetInputPort("position"))
    builder.Connect(mapper.GetOutputPort("velocity_command"), integrator.get_input_port())
    builder.Connect(integrator.get_output_port(), scene.to_pose.get_input_port())
    pose = builder.AddNamedSystem("X_CO", CameraTargetPose(
        scene.plant, scene.arm, scene.camera_frame, scene.plate_frame))
    builder.Connect(integrator.get_output_port(), pose.get_input_port())

    for name in ("camera_twist", "status", "error"):
        builder.ExportOutput(controller.GetOutputPort(name), name)
    builder.ExportOutput(detector.GetOutputPort("features"), "features")
    builder.ExportOutput(desired.get_output_port(), "desired_features")
    builder.ExportOutput(estimator.GetOutputPort("condition_number"), "condition_number")
    builder.ExportOutput(pose.GetOutputPort("X_CO"), "X_CO")
    builder.ExportOutput(detector.GetOutputPort("features"), "image_points")
    builder.ExportOutput(detector.GetOutputPort("depths"), "depths")
    builder.ExportOutput(detector.GetOutputPort("visibility"), "visibility")
    builder.ExportOutput(integrator.get_output_port(), "q")
    for name in ("velocity_command", "manipulability"):
        builder.ExportOutput(mapper.GetOutputPort(name), name)
    diagram = builder.Build()
    diagram.set_name(f"arm_ibvs_{scenario.interaction}")
    info = dict(camera=camera, q_desired=q_desired, s_star=s_star, Z_star=Z_star,
                initial_depths=at_initial["depths"], X_CdO=r.X_CdO)
    return diagram, info


def pose_error(X_CO, X_CdO):
    """(translation error [m], rotation error [rad]) between two RigidTransforms."""
    dX = X_CO.inverse().multiply(X_CdO)
    angle = float(np.linalg.norm(theta_u_from_rotation(dX.rotation().matrix())))
    return float(np.linalg.norm(X_CO.translation() - X_CdO.translation())), angle


def simulate(scenario, built=None):
    """Runs the loop period by period (``run_servo_loop``). Returns (Trace, summary);
    the summary also holds the final X_CO pose error from q. ``built`` is an
    optional (diagram, info) pair from ``build``."""
    diagram, info = built or build(scenario)
    depth_limit = scenario.divergence_depth_ratio * max(
        info["Z_star"].max(), info["initial_depths"].max())
    trace, outcome = run_servo_loop(
        diagram, period=scenario.period, max_steps=scenario.max_steps,
        camera=info["camera"], depth_limit=depth_limit)
    X_CO_final = np.eye(4)
    X_CO_final[:3, 3] = [trace[f"X_CO_{c}"][-1] for c in "xyz"]
    X_CO_final[:3, :3] = rotation_from_theta_u(
        np.array([trace[f"X_CO_tu{c}"][-1] for c in "xyz"]))
    dp, dtheta = pose_error(RigidTransform(X_CO_final), info["X_CdO"])
    e_norm = trace["e_norm"]
    summary = {
        "diagram": scenario.diagram, "interaction": scenario.interaction,
        "status": outcome, "steps": len(trace), "final_time": float(trace["t"][-1]),
        "initial_error": float(e_norm[0]), "final_error": float(e_norm[-1]),
        "final_position_error_m": dp, "final_rotation_error_deg": math.degrees(dtheta),
        "q_desired": [float(v) for v in info["q_desired"]],
    }
    return trace, summary


def run(scenario, out_dir, *, meshcat=False):
    """Simulates ``scenario`` and writes trace.csv, summary.json and plots.png into
    ``out_dir``. Returns the summary. (The Meshcat recording is not there yet.)"""
    import os
    import time

    from drake_vs.reporting.plots import plot_servo_run
    from drake_vs.reporting.trace import write_summary

    if meshcat:
        raise ValueError("--meshcat: the arm_ibvs loop does not draw Meshcat yet")
    os.makedirs(out_dir, exist_ok=True)
    start = time.perf_counter()
    built = build(scenario)
    trace, summary = simulate(scenario, built)
    summary["wall_time_s"] = time.perf_counter() - start
    trace.write_csv(os.path.join(out_dir, "trace.csv"))
    write_summary(os.path.join(out_dir, "summary.json"), summary)
    info = built[1]
    camera = info["camera"]
    plot_servo_run(
        trace, desired_pixels=camera.normalized_to_pixel(info["s_star"].reshape(-1, 2)),
        image_size=(camera.width, camera.height), X_CdO=info["X_CdO"].GetAsMatrix4(),
        path=os.path.join(out_dir, "plots.png"),
        title=f"arm_ibvs ({scenario.interaction}): {summary['status']} after "
              f"{summary['steps']} steps")
    return summary
