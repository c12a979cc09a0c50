"""Teaching an eye-in-hand arm its goal (34.7): place the arm where the camera
sees the target at the desired pose (inverse kinematics), render the image there
and detect the disks; s* and Z* are what the detector measured, through the same
(possibly miscalibrated) intrinsics as the loop."""

import dataclasses

import numpy as np
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder

from drake_vs.estimation import EstimationStatus, estimate_pose_pnp
from drake_vs.loops.ports import Goal
from drake_vs.loops.sensors import AddDiskCamera
from drake_vs.scenes.arm_station import AddArmStation
from drake_vs.scenes.camera_ik import solve_camera_ik

__all__ = ["DESIRED_FEATURE_SOURCES", "TaughtGoal", "teach_arm_goal"]

# Where s*, Z* come from: rendered and detected at the goal, or the model projected.
DESIRED_FEATURE_SOURCES = ("taught", "model")


@dataclasses.dataclass(frozen=True)
class TaughtGoal:
    """What teaching gives.

    Attributes:
        goal: the Goal (s*, Z*, and X_CdO: for a taught image, the pose PnP finds
            in it, so that a pose-based scheme aims at what it will measure there).
        q_desired: the arm's q at the goal (IK), or None for a model goal the arm
            cannot reach.
    """

    goal: Goal
    q_desired: np.ndarray | None


def teach_arm_goal(*, p_OP, X_WO, X_CdO, q_initial, camera_config, camera, source):
    """Teaches the arm's goal; ``source`` is "taught" or "model".

    Args:
        p_OP: (n, 3) the target's disk centres in its frame.
        X_WO: the target in the world; X_CdO: the desired target pose in C.
        q_initial: the arm's start.
        camera_config: the wrist CameraConfig; camera: the detector's intrinsics.

    Raises:
        ValueError: if X_CO_desired is unreachable (taught) or the disks are not
            all seen (and ranged) at the desired or the initial configuration.
    """
    builder = DiagramBuilder()
    station = AddArmStation(builder, X_WO=X_WO, q_initial=q_initial)
    _, detector, _ = AddDiskCamera(builder, config=camera_config, camera=camera,
                                   plant=station.plant, scene_graph=station.scene_graph)
    builder.ExportInput(station.velocity_command, "unused_velocity")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    diagram.get_input_port(0).FixValue(context, np.zeros(len(q_initial)))
    integrator = diagram.GetSubsystemByName("velocity_integrator")

    def detect(q):
        integrator.set_integral_value(integrator.GetMyMutableContextFromRoot(context), q)
        detector_context = detector.GetMyContextFromRoot(context)
        return {name: detector.GetOutputPort(name).Eval(detector_context).copy()
                for name in ("features", "visibility", "depths")}

    try:
        q_desired = solve_camera_ik(station.plant, station.arm, station.camera_frame,
                                    station.plate_frame, X_CdO, q_initial)
    except ValueError:
        if source == "taught":
            raise ValueError("X_CO_desired: the arm cannot reach it (inverse "
                             "kinematics from q_initial did not converge)") from None
        q_desired = None  # A model goal may be out of reach: the loop will tell.
    at_initial = detect(q_initial)
    if not np.all(at_initial["visibility"] == 1):
        raise ValueError(f"q_initial: disks not seen: visibility {at_initial['visibility']}")
    if source == "model":
        model = Goal.FromModel(p_OP, X_CdO, RigidTransform())
        s_star, Z_star, X_CdO_goal = model.s_star, model.Z_star, X_CdO
    else:
        at_desired = detect(q_desired)
        if not (np.all(at_desired["visibility"] == 1) and np.all(at_desired["depths"] > 0)):
            raise ValueError("X_CO_desired: the camera does not see (and range) all "
                             "disks there")
        s_star, Z_star = at_desired["features"], at_desired["depths"]
        pnp = estimate_pose_pnp(p_OP, s_star.reshape(-1, 2))
        X_CdO_goal = (RigidTransform(pnp.X_CO) if pnp.status == EstimationStatus.OK
                      else X_CdO)
    goal = Goal(p_OP=np.asarray(p_OP, dtype=float), s_star=s_star, Z_star=Z_star,
                X_CdO=X_CdO_goal, s_initial=at_initial["features"],
                Z_initial=at_initial["depths"])
    return TaughtGoal(goal=goal, q_desired=q_desired)
