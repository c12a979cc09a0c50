"""Where must the arm be for its camera to see a target from a given pose?
Newton iterations on the plant's kinematics (layer 4)."""

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from drake_vs.spatial import theta_u_from_rotation


def solve_camera_ik(plant, model_instance, camera_frame, target_frame, X_CT, q_guess,
                    *, iterations=100, tolerance=1e-12):
    """Returns the instance positions q with X_CT(q) = ``X_CT`` (camera C, target T).

    Gauss–Newton on the world-frame pose error [θu; Δp] of the camera, with the
    camera's spatial-velocity Jacobian; the target frame must not move with q.
    The solution is the one reached from ``q_guess`` (no joint limits applied).

    Args:
        plant: a finalized MultibodyPlant.
        model_instance: the arm; its nq = nv positions are solved for.
        camera_frame, target_frame: frames of ``plant``.
        X_CT: RigidTransform, the target in the camera frame.
        q_guess: (nq,) the start.
        iterations: the most Newton steps.
        tolerance: stop when ‖[θu; Δp]‖ < tolerance (rad, m).

    Raises:
        ValueError: if the iterations do not converge (pose unreachable from
            ``q_guess``).
    """
    context = plant.CreateDefaultContext()
    q = np.array(q_guess, dtype=float)
    world = plant.world_frame()
    columns = plant.GetVelocitiesFromArray(
        model_instance, np.arange(plant.num_velocities(), dtype=float)).astype(int)
    X_WT = plant.CalcRelativeTransform(context, world, target_frame)
    X_WC_goal = X_WT.multiply(X_CT.inverse())
    for _ in range(iterations):
        plant.SetPositions(context, model_instance, q)
        X_WC = plant.CalcRelativeTransform(context, world, camera_frame)
        R_error = X_WC_goal.rotation().multiply(X_WC.rotation().inverse())
        error = np.concatenate([theta_u_from_rotation(R_error.matrix()),
                                X_WC_goal.translation() - X_WC.translation()])
        if error @ error < tolerance ** 2:
            return q
        # Rows [ω; v] in world, matching [θu; Δp] (Drake's order, no reordering).
        J = plant.CalcJacobianSpatialVelocity(
            context, JacobianWrtVariable.kV, camera_frame, np.zeros(3), world, world)
        q = q + np.linalg.lstsq(J[:, columns], error, rcond=None)[0]
    raise ValueError("inverse kinematics did not converge to the camera pose")
