"""The chapter's kinematic closed loop: a free-flying camera servoing on a target's
points, with any scheme (``scheme: !IbvsPoints {...}``, ``!PbvsCto {}``, …).

point projector (exact, no rendering) → scheme → law → FreeFlyingCamera → projector.
``load_scenario`` reads a YAML, ``build`` returns a BuiltLoop, ``simulate`` a
RunResult, ``run`` writes trace, summary, plots and a Meshcat recording.
"""

import dataclasses
import math

import numpy as np
from pydrake.common.schema import Transform
from pydrake.geometry import Rgba, Sphere
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder

from drake_vs.camera_model import PinholeCamera
from drake_vs.checks import (
    check_integer,
    check_positive,
    check_range,
    check_shape,
    check_transform,
)
from drake_vs.loops import (
    AddFreeCamera,
    AddPointSensor,
    AddServoScheme,
    BuiltLoop,
    ExportLoopOutputs,
    Goal,
    RunResult,
    ServoSettings,
    check_points_visible,
    depth_limit,
    run_and_write,
    run_built_loop,
    summarize_run,
)
from drake_vs.loops.scene_checks import (
    check_fov_y_deg,
    check_image_size,
    check_scheme_views,
    check_target_points,
)
from drake_vs.loops.target_configs import Fixed, Occlusion
from drake_vs.loops.target_motion import AddTargetMotion
from drake_vs.systems import (
    CameraPathVisualizer,
    FeatureNoise,
    MeshcatPoseSetter,
    TimedOcclusion,
)

# The largest feature noise a scenario may ask for [px]: beyond, the noise is
# larger than the target's image (~100 px) in the tutorial's 640×480 camera.
MAX_NOISE_PX = 20.0
_SQUARE = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]]
_TARGET_COLOR = Rgba(0.9, 0.1, 0.1, 1.0)


@dataclasses.dataclass
class CameraIntrinsics:
    """A pinhole camera as Drake's CameraInfo(width, height, fov_y) builds it."""

    width: int = 640
    height: int = 480
    fov_y_deg: float = 60.0

    def Build(self):
        check_image_size("camera", self.width, self.height)
        check_fov_y_deg("camera.fov_y_deg", self.fov_y_deg)
        try:
            return PinholeCamera.FromFovY(self.width, self.height, self.fov_y_deg)
        except ValueError as e:
            raise ValueError(f"camera: {e}") from None


@dataclasses.dataclass
class Scenario(ServoSettings):
    """A free-flying camera scenario (see diagrams/free_camera_*.yaml).

    The servo fields (``scheme``, ``gain``, ``period``, ``max_steps``,
    ``stop_error``, ``divergence_depth_ratio``, ``max_wall_s``) are ServoSettings'.
    ``target_points`` keep to ``check_target_points`` (as many as the scheme needs,
    distinct, not on a line, …). Poses: X_CO_*
    are the target in the camera frame (ᶜM_o); the world frame is the initial
    camera frame unless X_WC_initial says otherwise. ``max_linear_speed`` and
    ``max_angular_speed`` saturate the applied twist (.inf: none).
    ``feature_noise_px`` adds Gaussian noise of that σ [px] to the measured image
    points (one draw per period, ``noise_seed``); the trace then has the true
    (noise-free) pixel error beside the measured one. ``target`` moves the
    target from X_WC_initial · X_CO_initial (ServoSettings); ``occlusion`` hides
    some of its points for a while.
    """

    diagram: str = "free_camera"
    target_points: list[list[float]] = dataclasses.field(
        default_factory=lambda: [list(p) for p in _SQUARE])
    X_CO_initial: Transform = dataclasses.field(default_factory=Transform)
    X_CO_desired: Transform = dataclasses.field(default_factory=Transform)
    X_WC_initial: Transform = dataclasses.field(default_factory=Transform)
    camera: CameraIntrinsics = dataclasses.field(default_factory=CameraIntrinsics)
    max_linear_speed: float = math.inf
    max_angular_speed: float = math.inf
    feature_noise_px: float = 0.0
    noise_seed: int = 0
    occlusion: Occlusion = dataclasses.field(default_factory=Occlusion)


load_scenario = Scenario.Load  # (*, filename=None, data=None) -> Scenario


@dataclasses.dataclass
class Setup:
    """The scenario resolved for the build: validated, poses as RigidTransforms."""

    p_OP: np.ndarray
    X_CO_initial: RigidTransform
    X_CdO: RigidTransform
    X_WC_initial: RigidTransform
    camera: PinholeCamera


def resolve(scenario):
    """Checks every field once; raises ValueError naming the first bad one."""
    scenario.ValidateServoSettings("free_camera")
    check_positive("max_linear_speed", scenario.max_linear_speed, allow_inf=True)
    check_positive("max_angular_speed", scenario.max_angular_speed, allow_inf=True)
    check_range("feature_noise_px", scenario.feature_noise_px, at_least=0.0,
                at_most=MAX_NOISE_PX, unit=" px")
    check_integer("noise_seed", scenario.noise_seed, minimum=0, maximum=2**63 - 1)
    p_OP = check_shape("target_points", scenario.target_points, (None, 3))
    scenario.occlusion.Validate("occlusion", len(p_OP))
    check_target_points("target_points", p_OP, scenario.scheme)
    camera = scenario.camera.Build()
    X_CdO = check_transform("X_CO_desired", scenario.X_CO_desired)
    check_points_visible("X_CO_desired", X_CdO.GetAsMatrix4(), p_OP, camera)
    return resolve_start(scenario, Setup(p_OP, None, X_CdO, None, camera))


def resolve_start(scenario, setup):
    """The start's part of ``resolve``: checks X_CO_initial and X_WC_initial
    against ``setup``, resolved from a scenario that differs from this one at
    most in those two fields (what a batch of starts shares is checked once).
    Returns ``setup`` with this scenario's start."""
    X_CO_initial = check_transform("X_CO_initial", scenario.X_CO_initial)
    X_WC_initial = check_transform("X_WC_initial", scenario.X_WC_initial)
    check_points_visible("X_CO_initial", X_CO_initial.GetAsMatrix4(), setup.p_OP,
                         setup.camera)
    check_scheme_views(scenario.scheme, setup.p_OP, setup.X_CdO.GetAsMatrix4(),
                       X_CO_initial.GetAsMatrix4())
    return dataclasses.replace(setup, X_CO_initial=X_CO_initial,
                               X_WC_initial=X_WC_initial)


def build(scenario, *, meshcat=None):
    """Returns the BuiltLoop of ``scenario``.

    The diagram exports ExportLoopOutputs' outputs (``camera_twist``, ``status``,
    ``error``, ``features``, ``desired_features``, ``condition_number`` where the
    law has an L̂, ``X_CO``, ``X_WC``, ``image_points`` (the projected target
    points, normalised, as measured: noisy with ``feature_noise_px``), ``depths``,
    ``visibility``, ``command_scale``), ``applied_camera_twist`` and, with noise,
    ``true_image_points`` (the exact projection).

    Args:
        scenario: a Scenario.
        meshcat: a ``pydrake.geometry.Meshcat`` to draw the target, the camera's
            frustum and its path in, or None.
    """
    setup = resolve(scenario)
    goal = Goal.FromModel(setup.p_OP, setup.X_CdO, setup.X_CO_initial)
    X_WO = setup.X_WC_initial.multiply(setup.X_CO_initial)
    builder = DiagramBuilder()
    camera = AddFreeCamera(builder, period=scenario.period,
                           X_WC_initial=setup.X_WC_initial,
                           max_linear_speed=scenario.max_linear_speed,
                           max_angular_speed=scenario.max_angular_speed)
    X_WC = camera.GetOutputPort("X_WC")
    projector, measurements = AddPointSensor(
        builder, p_OP=setup.p_OP, X_WO=X_WO, camera=setup.camera, X_WC=X_WC)
    extra = {"applied_camera_twist": camera.GetOutputPort("applied_camera_twist")}
    target = _add_target(builder, scenario, X_WO, projector, extra)
    if scenario.occlusion.duration > 0.0:
        measurements = _add_occlusion(builder, scenario.occlusion, measurements)
    if scenario.feature_noise_px > 0.0:
        noise = builder.AddNamedSystem("feature_noise", FeatureNoise.FromPixels(
            num_features=measurements.features.size(), std_px=scenario.feature_noise_px,
            focal_length_px=setup.camera.focal_x, period=scenario.period,
            seed=scenario.noise_seed))
        builder.Connect(measurements.features, noise.GetInputPort("features"))
        extra["true_image_points"] = measurements.features
        measurements = dataclasses.replace(
            measurements, features=noise.GetOutputPort("noisy_features"))
    scheme, law = AddServoScheme(builder, settings=scenario, goal=goal,
                                 measurements=measurements,
                                 camera_twist_input=camera.GetInputPort("camera_twist"),
                                 applied_twist=camera.GetOutputPort("applied_camera_twist"),
                                 camera=setup.camera,
                                 V_WO=target.V_WO if target else None)
    ExportLoopOutputs(builder, scheme=scheme, law=law, measurements=measurements,
                      X_CO=measurements.X_CO, X_WC=X_WC,
                      command_scale=camera.GetOutputPort("command_scale"), extra=extra)
    view = None
    if meshcat is not None:
        view = _add_meshcat(builder, meshcat, setup, X_WO, X_WC, scenario.period,
                            target)
    diagram = builder.Build()
    diagram.set_name(f"free_camera_{scenario.scheme.name}")
    return BuiltLoop(
        diagram=diagram, setup=setup, goal=goal, X_CdO=setup.X_CdO, camera=setup.camera,
        depth_limit=depth_limit(scenario, goal.Z_initial, goal.Z_star),
        title=_title(scenario), view=view)


def _add_target(builder, scenario, X_WO, projector, extra):
    """A moving target's TargetMotionPorts, its X_WO driving the projector (its
    pose recorded in ``extra``), or None for a fixed one."""
    if isinstance(scenario.target, Fixed):
        return None
    target = AddTargetMotion(builder, target=scenario.target, X_WO_initial=X_WO)
    builder.Connect(target.X_WO, projector.GetInputPort("X_WO"))
    extra.update(target.extra)
    return target


def _add_occlusion(builder, occlusion, measurements):
    """The measurements with ``occlusion``'s points reported lost in its window."""
    mask = builder.AddNamedSystem("occlusion", TimedOcclusion(
        num_points=measurements.depths.size(), points=occlusion.points,
        start=occlusion.start, duration=occlusion.duration))
    builder.Connect(measurements.visibility, mask.GetInputPort("visibility"))
    return dataclasses.replace(measurements, visibility=mask.GetOutputPort("visibility"))


def _title(scenario):
    interaction = getattr(scenario.scheme, "interaction", None)
    return scenario.scheme.name + (f" ({interaction})" if interaction else "")


def _add_meshcat(builder, meshcat, setup, X_WO, X_WC, period, target=None):
    """Draws the target points and outline (in the target's frame, posed from the
    moving ``target`` if given); records the camera's frustum and path.
    Returns the viewer's (eye, target) in the world."""
    p_OP = setup.p_OP.T
    for i, p in enumerate(p_OP.T):
        meshcat.SetObject(f"/target/point{i}", Sphere(0.01), _TARGET_COLOR)
        meshcat.SetTransform(f"/target/point{i}", RigidTransform(p))
    meshcat.SetLine("/target/outline", np.hstack([p_OP, p_OP[:, :1]]), 2.0,
                    _TARGET_COLOR)
    meshcat.SetTransform("/target", X_WO)
    if target is not None:
        setter = builder.AddNamedSystem("target_visualizer", MeshcatPoseSetter(
            meshcat, "/target", period=period))
        builder.Connect(target.X_WO, setter.GetInputPort("X_WB"))
    p_WP = X_WO.multiply(p_OP)
    CameraPathVisualizer.AddToBuilder(builder, meshcat, X_WC, setup.camera,
                                      period=period, frustum_depth=0.1,
                                      tube_radius=0.004, path_redraw_period=0.5)
    centre = p_WP.mean(axis=1)
    start = setup.X_WC_initial.translation()
    # From the side of the start-to-target segment (Meshcat's up, +z, is the
    # optical axis of a world frame taken at the initial camera), far enough to
    # show both; no floor grid, which would stand in the image plane.
    meshcat.SetProperty("/Grid", "visible", False)
    middle = 0.5 * (start + centre)
    eye = middle + 1.1 * np.linalg.norm(centre - start) * np.array([0.8, -0.55, 0.25])
    return eye, middle


def simulate(scenario, *, built=None, simulator_hook=None, stop_when_lost=True):
    """Runs the loop sample by sample (``run_servo_loop`` gives the row
    convention and the stop rules). Returns a RunResult."""
    run = run_built_loop(built or build(scenario), scenario,
                         simulator_hook=simulator_hook, stop_when_lost=stop_when_lost)
    return RunResult(run.trace, summarize_run(run, scenario))


def run(scenario, out_dir, *, meshcat=False):
    """Simulates ``scenario`` and writes trace.csv, summary.json, plots.png and
    meshcat.html into ``out_dir``; with ``meshcat=True`` the scene is also served
    live while it runs. Returns the summary."""
    return run_and_write(scenario, out_dir, build=build, simulate=simulate, live=meshcat)
