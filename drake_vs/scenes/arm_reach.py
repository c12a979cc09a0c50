"""Can the arm keep its camera on a path? A build-time check of a moving target's
camera path against the arm's reach and its joint position and velocity limits
(layer 4).

To hold a moving target O at the desired pose X_CdO in its camera, the arm's
camera must follow X_WC(t) = X_WO(t) · X_CdO⁻¹ (the caller computes it from the
target's motion). ``check_camera_path_reachable`` solves the camera's inverse
kinematics at each sample, warm-started from the previous sample's solution (so
the joints follow one continuous branch, as the servoed arm would), with the
joints kept inside their position limits, and checks the joint speed between
consecutive solutions against the velocity limits. It raises ValueError naming
the scenario field and the time of the first sample that fails.

The IK is ``solve_camera_ik``'s Gauss–Newton on the world-frame pose error
[θu; Δp] with the camera's Jacobian, but bounded (each step is projected onto
the position limits; a joint at its limit stays there), with one plant context
for the whole path, and it returns the residual error where ``solve_camera_ik``
raises: the residual is what says how far out of reach a pose is.
``reach_frame_pose`` offers that bounded solve for one pose of any frame that
moves with the arm (a camera, the tool markers of eye-to-hand servoing).
"""

import dataclasses
import math

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable

from drake_vs.checks import check_positive, check_shape
from drake_vs.scenes.arm import AddViper850
from drake_vs.scenes.arm_station import POSITION_LIMIT_MARGIN
from drake_vs.spatial import theta_u_from_rotation
from drake_vs.systems import TargetTrajectorySource

__all__ = ["FramePoseReach", "check_arm_target_path", "check_camera_path_reachable",
           "reach_frame_pose"]

# The Gauss–Newton loop stops below this error (rad, m) or when its step stalls.
_CONVERGED = 1e-10
# The largest joint step of one iteration [rad]: keeps a far start from jumping
# to another branch of the IK.
_MAX_STEP = 0.5


def check_camera_path_reachable(field, *, plant, model_instance, camera_frame,
                                X_WC_path, times, q_initial,
                                position_lower_limits=None, position_upper_limits=None,
                                velocity_limits=None, position_tolerance=1e-4,
                                rotation_tolerance=1e-3, iterations=50):
    """Checks that the arm can hold its camera on the poses ``X_WC_path`` at
    ``times`` (module docstring) and returns the joint path that does.

    The first sample's IK starts from ``q_initial`` (clipped into the limits),
    each later one from the previous solution. The joint speed is checked
    between consecutive samples only, not from ``q_initial`` to the first
    sample (the servo first has to converge there).

    Args:
        field: the scenario field the path comes from; every message starts
            with it.
        plant: a finalized MultibodyPlant with the arm (e.g. ``station.plant``).
        model_instance: the arm's instance (nq = nv, e.g. revolute joints).
        camera_frame: the camera's frame of ``plant``.
        X_WC_path: the N camera poses in the world, RigidTransforms.
        times: the N strictly increasing sample times [s].
        q_initial: (nq,) the arm's start, the first warm start [rad].
        position_lower_limits, position_upper_limits: (nq,) the joint range
            [rad] (default: the plant's; ``ArmStation``'s are a margin inside).
        velocity_limits: (nv,) the largest joint speeds > 0 [rad/s] (default:
            the plant's ``GetVelocityUpperLimits()`` for the instance, the URDF's
            ``<limit velocity=>``).
        position_tolerance, rotation_tolerance: the largest camera position [m]
            and rotation [rad] errors a reached sample may have.
        iterations: the most Gauss–Newton steps per sample.

    Returns:
        (N, nq) the joint positions that put the camera on each sample.

    Raises:
        ValueError: ``f"{field}: ..."`` at the first sample (in time) that the
            arm cannot reach within its limits (with the residual error and the
            joints at a limit), or whose joint speed |Δq|/Δt from the previous
            sample exceeds a joint's velocity limit (naming the joint, the speed
            needed and the limit); or bad arguments (naming the argument).
    """
    reach = _ArmReach(plant, model_instance, camera_frame, position_lower_limits,
                      position_upper_limits, velocity_limits)
    times = check_shape("times", times, (None,))
    if times.size < 1 or len(X_WC_path) != times.size:
        raise ValueError(f"X_WC_path, times: need ≥ 1 pose and as many times, got "
                         f"{len(X_WC_path)} poses and {times.size} times")
    if not np.all(np.diff(times) > 0.0):
        raise ValueError(f"times: must be strictly increasing, got {times.tolist()}")
    for i, X_WC in enumerate(X_WC_path):
        if not isinstance(X_WC, RigidTransform):
            raise ValueError(f"X_WC_path[{i}]: must be a RigidTransform, got {X_WC!r}")
    q = np.clip(check_shape("q_initial", q_initial, (reach.nq,)), reach.lower,
                reach.upper)
    position_tolerance = check_positive("position_tolerance", position_tolerance)
    rotation_tolerance = check_positive("rotation_tolerance", rotation_tolerance)
    if not isinstance(iterations, int) or iterations < 1:
        raise ValueError(f"iterations: must be an integer ≥ 1, got {iterations!r}")

    path = np.empty((times.size, reach.nq))
    for i, (t, X_WC) in enumerate(zip(times, X_WC_path)):
        q, rotation_error, position_error = reach.Solve(X_WC, q, iterations)
        if position_error > position_tolerance or rotation_error > rotation_tolerance:
            at_limit = reach.JointsAtLimits(q)
            raise ValueError(
                f"{field}: the arm cannot reach the camera pose at t = {t:.6g} s "
                f"within its joint limits: the closest it gets is "
                f"{position_error:.3g} m and {math.degrees(rotation_error):.3g}° "
                f"away (tolerance {position_tolerance:.3g} m, "
                f"{math.degrees(rotation_tolerance):.3g}°)"
                + (f"; at a limit: {', '.join(at_limit)}" if at_limit else ""))
        if i > 0:
            reach.CheckSpeed(field, path[i - 1], q, times[i - 1], t)
        path[i] = q
    return path


@dataclasses.dataclass(frozen=True)
class FramePoseReach:
    """What ``reach_frame_pose`` reached.

    Attributes:
        q: (nq,) the joint positions at the end, within the limits [rad].
        rotation_error: ‖θu‖ of the frame's rotation error there [rad].
        position_error: ‖Δp‖ of its position error there [m].
        joints_at_limits: one text per joint at a limit ("joint5 at 120° (range
            [...])"), empty if none.
    """

    q: np.ndarray
    rotation_error: float
    position_error: float
    joints_at_limits: tuple


def reach_frame_pose(plant, model_instance, frame, X_WF_goal, q_start, *,
                     position_lower_limits=None, position_upper_limits=None,
                     iterations=50):
    """The bounded Gauss–Newton of ``check_camera_path_reachable`` (module
    docstring) for one pose: moves ``frame`` toward ``X_WF_goal`` from ``q_start``
    (clipped into the limits), each step projected onto the position limits, and
    returns where it got, with the residual error (it does not raise for an
    unreachable pose: the caller judges the residual).

    Args:
        plant: a finalized MultibodyPlant with the arm.
        model_instance: the arm's instance (nq = nv).
        frame: a frame of ``plant`` that moves with the arm.
        X_WF_goal: RigidTransform, the frame's desired pose in the world.
        q_start: (nq,) the start [rad].
        position_lower_limits, position_upper_limits: (nq,) the joint range [rad]
            (default: the plant's).
        iterations: the most Gauss–Newton steps.

    Returns:
        FramePoseReach.

    Raises:
        ValueError: bad arguments (naming the argument).
    """
    reach = _ArmReach(plant, model_instance, frame, position_lower_limits,
                      position_upper_limits, None)
    if not isinstance(X_WF_goal, RigidTransform):
        raise ValueError(f"X_WF_goal: must be a RigidTransform, got {X_WF_goal!r}")
    if not isinstance(iterations, int) or iterations < 1:
        raise ValueError(f"iterations: must be an integer ≥ 1, got {iterations!r}")
    q = np.clip(check_shape("q_start", q_start, (reach.nq,)), reach.lower, reach.upper)
    q, rotation_error, position_error = reach.Solve(X_WF_goal, q, iterations)
    return FramePoseReach(q=q, rotation_error=rotation_error,
                          position_error=position_error,
                          joints_at_limits=tuple(reach.JointsAtLimits(q)))


class _ArmReach:
    """The arm's kinematics and limits, with one plant context for a whole path."""

    def __init__(self, plant, model_instance, camera_frame, lower, upper,
                 velocity_limits):
        if not plant.is_finalized():
            raise ValueError("plant: must be finalized")
        self.nq = plant.num_positions(model_instance)
        if plant.num_velocities(model_instance) != self.nq:
            raise ValueError("model_instance: needs as many velocities as positions "
                             "(nq = nv)")
        self._plant, self._instance, self._frame = plant, model_instance, camera_frame
        self._context = plant.CreateDefaultContext()
        self._columns = plant.GetVelocitiesFromArray(
            model_instance, np.arange(plant.num_velocities(), dtype=float)).astype(int)
        self.lower = self._limits("position_lower_limits", lower,
                                  plant.GetPositionLowerLimits())
        self.upper = self._limits("position_upper_limits", upper,
                                  plant.GetPositionUpperLimits())
        if not np.all(self.lower <= self.upper):
            raise ValueError(f"position_lower_limits: must be ≤ position_upper_limits, "
                             f"got {self.lower.tolist()} and {self.upper.tolist()}")
        if velocity_limits is None:
            velocity_limits = plant.GetVelocitiesFromArray(
                model_instance, plant.GetVelocityUpperLimits())
        self.velocity_limits = check_shape("velocity_limits", velocity_limits,
                                           (self.nq,))
        if not np.all(self.velocity_limits > 0.0):
            raise ValueError(f"velocity_limits: must be > 0, got "
                             f"{self.velocity_limits.tolist()}")
        # The joint of each velocity column, in the instance's order.
        names = [""] * self.nq
        for index in plant.GetJointIndices(model_instance):
            joint = plant.get_joint(index)
            for k in range(joint.num_velocities()):
                column = joint.velocity_start() + k
                names[list(self._columns).index(column)] = joint.name()
        self.joint_names = names

    def _limits(self, name, value, plant_limits):
        if value is None:
            value = self._plant.GetPositionsFromArray(self._instance, plant_limits)
        return check_shape(name, value, (self.nq,))

    def Solve(self, X_WC_goal, q, iterations):
        """Bounded Gauss–Newton from ``q``: (q, ‖θu‖ [rad], ‖Δp‖ [m]) at the end."""
        plant, context, world = self._plant, self._context, self._plant.world_frame()
        R_goal, p_goal = X_WC_goal.rotation().matrix(), X_WC_goal.translation()
        q = np.array(q, dtype=float)
        for iteration in range(iterations + 1):
            plant.SetPositions(context, self._instance, q)
            X_WC = plant.CalcRelativeTransform(context, world, self._frame)
            error = np.concatenate([
                theta_u_from_rotation(R_goal @ X_WC.rotation().matrix().T),
                p_goal - X_WC.translation()])
            if error @ error < _CONVERGED ** 2 or iteration == iterations:
                break
            # Rows [ω; v] in world, matching [θu; Δp] (Drake's order).
            J = plant.CalcJacobianSpatialVelocity(
                context, JacobianWrtVariable.kV, self._frame, np.zeros(3), world,
                world)[:, self._columns]
            step = np.linalg.lstsq(J, error, rcond=None)[0]
            largest = np.abs(step).max()
            if largest > _MAX_STEP:
                step *= _MAX_STEP / largest
            q_next = np.clip(q + step, self.lower, self.upper)
            if np.abs(q_next - q).max() < 1e-14:
                break  # Stalled (at the limits, or a singular best fit).
            q = q_next
        return q, float(np.linalg.norm(error[:3])), float(np.linalg.norm(error[3:]))

    def JointsAtLimits(self, q):
        return [f"{name} at {math.degrees(q_i):.4g}° (range [{math.degrees(lo):.4g}°, "
                f"{math.degrees(hi):.4g}°])"
                for name, q_i, lo, hi in zip(self.joint_names, q, self.lower, self.upper)
                if q_i <= lo + 1e-9 or q_i >= hi - 1e-9]

    def CheckSpeed(self, field, q_before, q, t_before, t):
        speed = np.abs(q - q_before) / (t - t_before)
        ratio = speed / self.velocity_limits
        worst = int(np.argmax(ratio))
        if ratio[worst] > 1.0:
            raise ValueError(
                f"{field}: at t = {t:.6g} s the arm cannot keep up: "
                f"{self.joint_names[worst]} needs {speed[worst]:.3g} rad/s "
                f"(|Δq| = {abs(q[worst] - q_before[worst]):.3g} rad over "
                f"Δt = {t - t_before:.3g} s since t = {t_before:.6g} s), above its "
                f"velocity limit {self.velocity_limits[worst]:.3g} rad/s")


# A moving target's path is checked at the loop's period, as the servo samples
# it (a coarser step would average a fast sinusoid's joint speed away), in at
# most _MAX_PATH_SAMPLES samples (~0.3 ms each).
_MAX_PATH_SAMPLES = 2000


def check_arm_target_path(field, target, *, X_WO, X_CdO, duration, q_initial, period):
    """Checks that the Viper 850 can hold its camera at ``X_CdO`` from a target
    moving by ``target`` (a target config) from ``X_WO`` over [0, ``duration``],
    sampled every ``period`` [s]:
    the camera path X_WC(t) = X_WO(t) · X_CdO⁻¹ against the arm's reach and its
    position (``POSITION_LIMIT_MARGIN`` inside) and velocity limits
    (``check_camera_path_reachable``, warm-started from ``q_initial``). Raises
    ValueError naming ``field``."""
    plant = MultibodyPlant(0.0)
    arm = AddViper850(plant)
    plant.Finalize()
    step = max(period, duration / _MAX_PATH_SAMPLES)
    times = np.linspace(0.0, duration, max(2, int(np.ceil(duration / step)) + 1))
    source = TargetTrajectorySource(target.MakeMotion(), X_WO)
    X_CdC = X_CdO.inverse()
    lower = plant.GetPositionsFromArray(arm, plant.GetPositionLowerLimits())
    upper = plant.GetPositionsFromArray(arm, plant.GetPositionUpperLimits())
    check_camera_path_reachable(
        field, plant=plant, model_instance=arm,
        camera_frame=plant.GetFrameByName("camera_optical", arm),
        X_WC_path=[source.CalcPoseAt(t).multiply(X_CdC) for t in times], times=times,
        q_initial=q_initial, position_lower_limits=lower + POSITION_LIMIT_MARGIN,
        position_upper_limits=upper - POSITION_LIMIT_MARGIN)
