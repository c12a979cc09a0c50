"""The chapter's kinematic closed loop: a free-flying camera servoing on four points.

camera → projector → (interaction estimator | pose features) → controller → camera,
for the schemes ``ibvs_points`` (any L̂ mode), ``pbvs_cto`` (34.23) and
``pbvs_cstar_tc`` (34.25). Load a scenario with ``load_scenario`` (YAML), build it with
``build``, run it with ``simulate`` or, writing trace, summary and plots, ``run``.
"""

import dataclasses
import math

import numpy as np
from pydrake.common.schema import Transform
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder

from drake_vs.camera_model import PinholeCamera
from drake_vs.diagrams._scenario import (
    check_finite_pose,
    check_positive_number,
    check_points_visible,
    check_servo_fields,
    load_scenario_file,
)
from drake_vs.features.points import project_points
from drake_vs.diagrams._free_camera_schemes import SCHEMES
from drake_vs.diagrams._schemes import add_controller
from drake_vs.diagrams._servo_run import run_servo_loop
from drake_vs.reporting.trace import write_summary
from drake_vs.systems import FreeFlyingCamera, PointProjector


_SQUARE = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]]


@dataclasses.dataclass
class CameraIntrinsics:
    """A pinhole camera as Drake's CameraInfo(width, height, fov_y) builds it."""

    width: int = 640
    height: int = 480
    fov_y_deg: float = 60.0

    def Build(self):
        return PinholeCamera.FromFovY(self.width, self.height, self.fov_y_deg)


@dataclasses.dataclass
class Scenario:
    """A free-flying camera scenario (see diagrams/free_camera_*.yaml).

    Poses: X_CO_* are the target in the camera frame (ᶜM_o); the world frame is the
    initial camera frame unless X_WC_initial says otherwise. A run stops when
    ‖e‖ < stop_error (``converged``), after max_steps steps (``max_steps``), when a
    feature is lost (``features_lost``) or when a depth exceeds
    divergence_depth_ratio × the largest initial or desired depth, or a value
    stops being finite (``diverged``). ``scheme`` is one of
    ``_free_camera_schemes.SCHEMES``; ``interaction`` (the L̂ mode) applies to the
    image-feature schemes (``ibvs_*``); ``X_LR`` is the right camera of the stereo
    rig in the (left) camera frame, for ``ibvs_stereo``; ``gain_vz``, ``gain_wz``
    are λ_vz, λ_ωz of ``partitioned``; ``gamma_I``, ``gamma_P`` the thresholds of
    ``switching``; ``planned_duration`` T > 0 makes ``ibvs_points`` follow a
    planned s*(t) from s(0) to s* in T seconds (34.5.3).
    """

    diagram: str = "free_camera"
    scheme: str = "ibvs_points"
    interaction: str = "current"
    gain: float = 0.5
    period: float = 0.04
    max_steps: int = 1000
    stop_error: float = 1e-6
    target_points: list[list[float]] = dataclasses.field(
        default_factory=lambda: [list(p) for p in _SQUARE])
    X_CO_initial: Transform = dataclasses.field(default_factory=Transform)
    X_CO_desired: Transform = dataclasses.field(default_factory=Transform)
    X_WC_initial: Transform = dataclasses.field(default_factory=Transform)
    camera: CameraIntrinsics = dataclasses.field(default_factory=CameraIntrinsics)
    X_LR: Transform = dataclasses.field(
        default_factory=lambda: Transform(translation=[0.1, 0.0, 0.0]))
    gain_vz: float = 0.5
    gain_wz: float = 0.5
    gamma_I: float = 1.0
    gamma_P: float = 4.0
    planned_duration: float = 0.0
    max_linear_speed: float = math.inf
    max_angular_speed: float = math.inf
    divergence_depth_ratio: float = 20.0


def load_scenario(*, filename=None, data=None):
    """Loads a Scenario from a YAML file or string."""
    return load_scenario_file(Scenario, filename=filename, data=data)


@dataclasses.dataclass
class _Resolved:
    """The scenario as the build needs it, validated."""

    p_OP: np.ndarray
    X_CO_initial: RigidTransform
    X_CdO: RigidTransform
    X_WC_initial: RigidTransform
    camera: PinholeCamera
    X_LR: np.ndarray


def validate(scenario):
    """Checks every field; raises ValueError naming the first bad one."""
    check_servo_fields(scenario, "free_camera")
    if scenario.scheme not in SCHEMES:
        raise ValueError(f"scheme: unknown {scenario.scheme!r}; expected one of "
                         f"{tuple(SCHEMES)}")
    for name in ("gain_vz", "gain_wz", "gamma_I", "gamma_P"):
        check_positive_number(name, getattr(scenario, name))
    if not (isinstance(scenario.planned_duration, (int, float))
            and 0 <= scenario.planned_duration < math.inf):
        raise ValueError(f"planned_duration: must be ≥ 0 s, got {scenario.planned_duration!r}")
    if scenario.planned_duration > 0 and scenario.scheme != "ibvs_points":
        raise ValueError("planned_duration: feature planning is for scheme ibvs_points")
    for name in ("max_linear_speed", "max_angular_speed"):
        value = getattr(scenario, name)
        if not (isinstance(value, (int, float)) and value > 0 and not math.isnan(value)):
            raise ValueError(f"{name}: must be positive (or .inf), got {value!r}")
    try:
        p_OP = np.array(scenario.target_points, dtype=float)
    except ValueError:
        raise ValueError("target_points: every point needs 3 coordinates") from None
    if p_OP.ndim != 2 or p_OP.shape[1] != 3:
        raise ValueError(f"target_points: expected a list of [x, y, z], got shape {p_OP.shape}")
    if scenario.scheme == "ibvs_points" and p_OP.shape[0] < 3:
        raise ValueError(f"target_points: IBVS of 6 dof needs at least 3 points "
                         f"(k ≥ 6 features), got {p_OP.shape[0]}")
    if not np.all(np.isfinite(p_OP)):
        raise ValueError("target_points: values must be finite")
    try:
        camera = scenario.camera.Build()
    except ValueError as e:
        raise ValueError(f"camera: {e}") from None
    X_CO_initial = check_finite_pose("X_CO_initial", scenario.X_CO_initial)
    X_CdO = check_finite_pose("X_CO_desired", scenario.X_CO_desired)
    X_WC_initial = check_finite_pose("X_WC_initial", scenario.X_WC_initial)
    check_points_visible("X_CO_initial", X_CO_initial.GetAsMatrix4(), p_OP, camera)
    check_points_visible("X_CO_desired", X_CdO.GetAsMatrix4(), p_OP, camera)
    X_LR = check_finite_pose("X_LR", scenario.X_LR).GetAsMatrix4()
    return _Resolved(p_OP, X_CO_initial, X_CdO, X_WC_initial, camera, X_LR)


def build(scenario):
    """Returns the closed-loop Diagram of ``scenario``.

    Exported outputs: ``camera_twist``, ``applied_camera_twist``, ``status``,
    ``error``, ``features`` (the scheme's s), ``desired_features``,
    ``condition_number``, ``X_WC``, ``X_CO``, ``image_points`` (the projected
    target points, normalised), ``depths``, ``visibility``.
    """
    r = validate(scenario)
    X_WO = r.X_WC_initial.multiply(r.X_CO_initial)
    builder = DiagramBuilder()
    camera = builder.AddNamedSystem("camera", FreeFlyingCamera(
        period=scenario.period, X_WC_initial=r.X_WC_initial,
        max_linear_speed=scenario.max_linear_speed,
        max_angular_speed=scenario.max_angular_speed))
    projector = builder.AddNamedSystem("projector", PointProjector(
        p_OP=r.p_OP, X_WO=X_WO, camera=r.camera))
    builder.Connect(camera.GetOutputPort("X_WC"), projector.GetInputPort("X_WC"))

    scheme = SCHEMES[scenario.scheme](builder, scenario, r, projector)
    features, desired = scheme.features, scheme.desired_features
    controller = add_controller(builder, scenario, scheme,
                                projector.GetOutputPort("visibility"))
    builder.Connect(controller.GetOutputPort("camera_twist"),
                    camera.GetInputPort("camera_twist"))

    for port in (controller.GetOutputPort("camera_twist"),
                 camera.GetOutputPort("applied_camera_twist"),
                 controller.GetOutputPort("status"), controller.GetOutputPort("error")):
        builder.ExportOutput(port, port.get_name())
    builder.ExportOutput(features, "features")
    builder.ExportOutput(desired, "desired_features")
    builder.ExportOutput(scheme.condition_number, "condition_number")
    for name, port in scheme.extra_outputs.items():
        builder.ExportOutput(port, name)
    builder.ExportOutput(camera.GetOutputPort("X_WC"), "X_WC")
    builder.ExportOutput(projector.GetOutputPort("X_CO"), "X_CO")
    builder.ExportOutput(projector.GetOutputPort("features"), "image_points")
    builder.ExportOutput(projector.GetOutputPort("depths"), "depths")
    builder.ExportOutput(projector.GetOutputPort("visibility"), "visibility")
    diagram = builder.Build()
    diagram.set_name(f"free_camera_{scenario.scheme}")
    return diagram


def simulate(scenario, diagram=None):
    """Runs the loop sample by sample (see ``run_servo_loop`` for the row
    convention and the stop rules). Returns (Trace, summary dict)."""
    r = validate(scenario)
    diagram = diagram or build(scenario)
    _, Z_initial = project_points(r.X_CO_initial.GetAsMatrix4(), r.p_OP)
    s_desired, Z_desired = project_points(r.X_CdO.GetAsMatrix4(), r.p_OP)
    desired_pixels = r.camera.normalized_to_pixel(s_desired.reshape(-1, 2))
    trace, outcome = run_servo_loop(
        diagram, period=scenario.period, max_steps=scenario.max_steps,
        camera=r.camera, desired_pixels=desired_pixels,
        depth_limit=scenario.divergence_depth_ratio * max(Z_initial.max(), Z_desired.max()))
    e_norm = trace["e_norm"]
    depths = trace[[f"Z{i}" for i in range(r.p_OP.shape[0])]]
    summary = {
        "diagram": scenario.diagram, "scheme": scenario.scheme,
        "interaction": scenario.interaction if scenario.scheme == "ibvs_points" else None,
        "status": outcome, "steps": len(trace), "final_time": float(trace["t"][-1]),
        "initial_error": float(e_norm[0]), "final_error": float(e_norm[-1]),
        "final_pixel_error_rms": float(trace["pixel_error_rms"][-1]),
        "min_depth": float(depths.min()), "max_depth": float(depths.max()),
    }
    return trace, summary


def run(scenario, out_dir, *, meshcat=False):
    """Simulates ``scenario`` and writes trace.csv, summary.json and plots.png into
    ``out_dir``. Returns the summary."""
    import os
    import time

    from drake_vs.reporting.plots import plot_servo_run

    if meshcat:
        raise ValueError("--meshcat: the free_camera loop has no 3-D scene to draw;"
                         " its plots.png shows the camera path")
    os.makedirs(out_dir, exist_ok=True)
    start = time.perf_counter()
    trace, summary = simulate(scenario)
    summary["wall_time_s"] = time.perf_counter() - start
    trace.write_csv(os.path.join(out_dir, "trace.csv"))
    write_summary(os.path.join(out_dir, "summary.json"), summary)
    r = validate(scenario)
    s_star, _ = project_points(r.X_CdO.GetAsMatrix4(), r.p_OP)
    plot_servo_run(
        trace, desired_pixels=r.camera.normalized_to_pixel(s_star.reshape(-1, 2)),
        image_size=(r.camera.width, r.camera.height), X_CdO=r.X_CdO.GetAsMatrix4(),
        path=os.path.join(out_dir, "plots.png"),
        title=f"{scenario.scheme}"
        + (f" ({scenario.interaction})" if scenario.scheme == "ibvs_points" else "")
        + f": {summary['status']} after {summary['steps']} steps")
    return summary
