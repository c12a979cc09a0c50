"""An independent check of the arm's camera pose: the Viper 850 and the target
plate (drake_vs.scenes.arm) in a MultibodyPlant of the test's own, the camera
pose X_CO from q by the plant's kinematics, and the pose distance by a formula of
the test's own (not drake_vs.spatial.pose_error, not FramePoseFromPositions, which
the summaries and the trace use)."""

import functools
import math

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from drake_vs.scenes.arm import AddTarget, AddViper850


@functools.lru_cache(maxsize=8)
def _plant(X_WO_key):
    X_WO = np.array(X_WO_key).reshape(4, 4)
    plant = MultibodyPlant(0.0)
    arm = AddViper850(plant)
    AddTarget(plant, X_WO=X_WO)
    plant.Finalize()
    return (plant, arm, plant.GetFrameByName("camera_optical", arm),
            plant.GetFrameByName("plate"))


def camera_pose_from_q(q, X_WO):
    """X_CO (a 4×4) of the arm at joint positions ``q`` [rad], the plate's frame O
    at ``X_WO`` (a RigidTransform or 4×4) in the world."""
    X_WO = np.asarray(X_WO.GetAsMatrix4() if hasattr(X_WO, "GetAsMatrix4") else X_WO,
                      dtype=float)
    plant, arm, camera, plate = _plant(tuple(X_WO.ravel()))
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, arm, np.asarray(q, dtype=float))
    return plant.CalcRelativeTransform(context, camera, plate).GetAsMatrix4()


def pose_distance(X_a, X_b):
    """(‖t_a − t_b‖ [m], the rotation angle of R_aᵀ R_b [rad]) of two 4×4 poses,
    the angle from the trace: cos θ = (tr(R_aᵀ R_b) − 1) / 2."""
    X_a, X_b = (np.asarray(X, dtype=float) for X in (X_a, X_b))
    distance = float(np.sqrt(np.sum((X_a[:3, 3] - X_b[:3, 3]) ** 2)))
    cos_angle = (np.trace(X_a[:3, :3].T @ X_b[:3, :3]) - 1.0) / 2.0
    # Near 0 arccos loses precision (√ of round-off): take the angle from the
    # skew part there, sin θ = ‖vee(R − Rᵀ)‖ / 2.
    R = X_a[:3, :3].T @ X_b[:3, :3]
    sin_angle = 0.5 * math.sqrt((R[2, 1] - R[1, 2]) ** 2 + (R[0, 2] - R[2, 0]) ** 2
                                + (R[1, 0] - R[0, 1]) ** 2)
    return distance, math.atan2(sin_angle, cos_angle)
