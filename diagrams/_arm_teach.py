"""Teaching the arm loop its goal (34.7): the wrist camera and detector, the
intrinsics the detector is given, and the desired image rendered at the goal."""

import dataclasses

import numpy as np
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder

from drake_vs.estimation import EstimationStatus, estimate_pose_pnp
from drake_vs.features.points import project_points
from drake_vs.scenes.arm import TARGET_POINTS_O
from drake_vs.scenes.arm_station import AddArmStation
from drake_vs.scenes.camera_ik import solve_camera_ik
from drake_vs.scenes.rgbd_camera import AddRgbdCamera, CameraModelFromConfig
from drake_vs.systems import FeatureDetector


def model_camera(config, intrinsics_error):
    """The intrinsics the detector is given: the true ones × (1 + intrinsics_error)."""
    true = CameraModelFromConfig(config)
    scale = 1.0 + intrinsics_error
    return dataclasses.replace(true, focal_x=true.focal_x * scale,
                               focal_y=true.focal_y * scale,
                               center_x=true.center_x * scale,
                               center_y=true.center_y * scale)


def add_camera_and_detector(builder, station, config, camera):
    """The wrist RgbdSensor from ``config`` and a FeatureDetector on it."""
    sensor = AddRgbdCamera(builder, config, plant=station.plant,
                           scene_graph=station.scene_graph)
    detector = FeatureDetector.AddToBuilder(builder, sensor, camera=camera)
    return sensor, detector


def teach(scenario, r):
    """The desired configuration and image: q* by inverse kinematics, then s*, Z*
    (taught: rendered and detected there; model: projected). Also checks what the
    camera sees at q_initial. ``r`` is ``arm_ibvs.validate(scenario)``.

    Returns:
        dict with q_desired (None for a model-based goal the arm cannot reach),
        s_star, Z_star, initial_depths.

    Raises:
        ValueError: if X_CO_desired is unreachable or the disks are not all seen
            (and ranged) at the desired or the initial configuration.
    """
    builder = DiagramBuilder()
    station = AddArmStation(builder, X_WO=r.X_WO, q_initial=r.q_initial)
    camera = model_camera(r.camera_config, scenario.intrinsics_error)
    _, detector = add_camera_and_detector(builder, station, r.camera_config, camera)
    builder.ExportInput(station.velocity_command, "unused_velocity")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    diagram.get_input_port(0).FixValue(context, np.zeros(6))
    integrator = diagram.GetSubsystemByName("velocity_integrator")

    def detect(q):
        integrator.set_integral_value(
            integrator.GetMyMutableContextFromRoot(context), q)
        detector_context = detector.GetMyContextFromRoot(context)
        return {name: detector.GetOutputPort(name).Eval(detector_context).copy()
                for name in ("features", "visibility", "depths")}

    try:
        q_desired = solve_camera_ik(station.plant, station.arm, station.camera_frame,
                                    station.plate_frame, r.X_CdO, r.q_initial)
    except ValueError:
        if scenario.desired_features == "taught":
            raise ValueError("X_CO_desired: the arm cannot reach it (inverse "
                             "kinematics from q_initial did not converge)") from None
        q_desired = None  # A model-based goal may be out of reach: the loop will tell.
    at_initial = detect(r.q_initial)
    if not np.all(at_initial["visibility"] == 1):
        raise ValueError(f"q_initial: disks not seen: visibility {at_initial['visibility']}")
    if scenario.desired_features == "model":
        s_star, Z_star = project_points(r.X_CdO.GetAsMatrix4(), TARGET_POINTS_O)
    else:
        at_desired = detect(q_desired)
        if not (np.all(at_desired["visibility"] == 1) and np.all(at_desired["depths"] > 0)):
            raise ValueError("X_CO_desired: the camera does not see (and range) all "
                             "disks there")
        s_star, Z_star = at_desired["features"], at_desired["depths"]
    # PBVS's desired pose when taught: what PnP makes of the taught image.
    pnp = estimate_pose_pnp(TARGET_POINTS_O, s_star.reshape(-1, 2))
    X_CdO_estimated = (RigidTransform(pnp.X_CO) if pnp.status == EstimationStatus.OK
                       else r.X_CdO)
    return dict(q_desired=q_desired, s_star=s_star, Z_star=Z_star,
                initial_depths=at_initial["depths"], X_CdO_estimated=X_CdO_estimated)
