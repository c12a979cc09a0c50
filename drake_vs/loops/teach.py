"""Teaching an eye-in-hand arm its goal (34.7): place the arm where the camera
sees the target at the desired pose (inverse kinematics), render the image there
and detect the disks; s* and Z* are what the detector measured, through the same
(possibly miscalibrated) intrinsics as the loop."""

import dataclasses

import numpy as np
from pydrake.math import RigidTransform

from drake_vs.estimation import EstimationStatus, estimate_pose_pnp
from drake_vs.loops.ports import Goal
from drake_vs.loops.probe import RenderedProbe
from drake_vs.scenes.camera_ik import solve_camera_ik

__all__ = ["DESIRED_FEATURE_SOURCES", "TaughtGoal", "teach_arm_goal",
           "teach_eye_to_hand_goal"]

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


def teach_arm_goal(*, p_OP, X_WO, X_CdO, q_initial, camera_config, camera, source,
                   distortion=None):
    """Teaches the arm's goal; ``source`` is "taught" or "model".

    Args:
        p_OP: (n, 3) the target's disk centres in its frame.
        X_WO: the target in the world; X_CdO: the desired target pose in C.
        q_initial: the arm's start.
        camera_config: the wrist CameraConfig; camera: the detector's intrinsics.
        distortion: the camera's LensDistortion (taught through the lens), or None.

    Raises:
        ValueError: if X_CO_desired is unreachable (taught) or the disks are not
            all seen (and ranged) at the desired or the initial configuration.
    """
    probe = RenderedProbe(camera_config=camera_config, camera=camera,
                          q_initial=q_initial, X_WO=X_WO, distortion=distortion)
    station, detect = probe.station, probe.detect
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


def teach_eye_to_hand_goal(probe, *, p_MP, q_desired, q_initial, X_CM_desired,
                           X_CM_initial, source):
    """Teaches a fixed camera's goal (34.7): with the arm at ``q_desired`` (the
    markers at ``X_CM_desired`` in the camera), render and detect the markers
    ``p_MP`` (source "taught"), or project them ("model"); the start's image at
    ``q_initial`` (the markers at ``X_CM_initial``). ``probe``: the eye-to-hand
    scene's RenderedProbe. Raises ValueError naming ``X_CM_desired`` or
    ``X_CM_initial`` if the camera does not see (and range) every marker there."""
    images = {}
    for field, q in (("X_CM_desired", q_desired), ("X_CM_initial", q_initial)):
        images[field] = probe.detect(q)
        if not (np.all(images[field]["visibility"] == 1)
                and np.all(images[field]["depths"] > 0)):
            raise ValueError(f"{field}: the camera does not see (and range) every "
                             f"marker there: visibility {images[field]['visibility']}")
    if source == "model":
        model = Goal.FromModel(p_MP, X_CM_desired, X_CM_initial)
        s_star, Z_star, X_CdM = model.s_star, model.Z_star, X_CM_desired
    else:
        s_star, Z_star = images["X_CM_desired"]["features"], images["X_CM_desired"]["depths"]
        pnp = estimate_pose_pnp(p_MP, s_star.reshape(-1, 2))
        X_CdM = (RigidTransform(pnp.X_CO) if pnp.status == EstimationStatus.OK
                 else X_CM_desired)
    goal = Goal(p_OP=np.asarray(p_MP, dtype=float), s_star=s_star, Z_star=Z_star,
                X_CdO=X_CdM, s_initial=images["X_CM_initial"]["features"],
                Z_initial=images["X_CM_initial"]["depths"])
    return TaughtGoal(goal=goal, q_desired=q_desired)
