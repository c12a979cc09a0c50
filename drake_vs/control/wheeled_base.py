"""The wheeled base's two visual-servo laws of 34.10 as functions (layer 2), on
a visually estimated target pose: the polar law (PBVS of the base pose) and the
redundancy law (the camera's planar pose, with the pan joint).


Both read the target pose X_CO estimated by PnP from the detected disks, the
target's known pose X_WO (the "map": the world frame is only where the target
is; every pose the laws use is relative to it) and the pan angle q_pan from the
base's encoder (its ``state``). From them:

    X_WC = X_WO · X_CO⁻¹,   (x_C, y_C, φ) its planar pose (φ the heading of z_C),
    θ = φ − q_pan,          p_B = p_C − d (cos θ, sin θ),

and the camera's planar pose error e = (x_C − x_C*, y_C − y_C*, wrap(φ − φ*))
against the goal camera pose X_WC*.
"""

import math

import numpy as np
from pydrake.math import RigidTransform

from drake_vs.control.unicycle import (camera_point_jacobian, polar_coordinates,
                                       polar_law, redundancy_law, wrap_angle)

__all__ = ["WHEELED_BASE_LAWS", "base_polar_coordinates", "planar_camera_pose",
           "wheeled_base_command"]

WHEELED_BASE_LAWS = ("polar", "redundancy")


def planar_camera_pose(X_WC):
    """(x_C, y_C, φ) of a camera pose (a RigidTransform or 4×4): its position on
    the floor plane and the heading φ = atan2 of its optical axis z_C in x–y."""
    T = X_WC.GetAsMatrix4() if isinstance(X_WC, RigidTransform) else np.asarray(X_WC)
    z = T[:3, 2]
    return float(T[0, 3]), float(T[1, 3]), math.atan2(z[1], z[0])


def base_polar_coordinates(camera_pose, camera_goal, pan, d):
    """(ρ, α, β) of the base against the base goal (``wheeled_base_command``)."""
    x, y, phi = camera_pose
    xg, yg, phig = camera_goal
    theta = phi - pan
    goal = np.array([xg - d * math.cos(phig), yg - d * math.sin(phig), phig])
    return np.array(polar_coordinates(x - d * math.cos(theta),
                                      y - d * math.sin(theta), theta, goal))


def wheeled_base_command(law, camera_pose, camera_goal, pan, *, d, gain=1.0,
                         polar_gains=(1.0, 3.0, -1.0), pan_gain=0.0, bearing=0.0,
                         parked=False):
    """The base's command for the camera's planar pose ``camera_pose`` =
    (x_C, y_C, φ) and the goal's ``camera_goal``, with the pan angle ``pan``.

    ``law`` "polar": the base pose B (θ = φ − q_pan, p_B = p_C − d (cos θ,
    sin θ)) against the base goal that puts the camera at the goal with the pan
    at 0 (θ* = φ*, p_B* = p_C* − d (cos θ*, sin θ*)), as (ρ, α, β)
    (``polar_coordinates``) → ``polar_law`` (v, ω). The law is discontinuous at
    the goal: no continuous time-invariant feedback can stabilise the unicycle
    there (Brockett; drake_vs.control.unicycle). The pan joint keeps the target
    in view as a secondary task: q̇_pan = −ω − k_pan · b, with b = ``bearing``
    the target's horizontal bearing in the image (atan2(x, z) of its centre in C,
    > 0 to the right), which cancels the base's turn and centres the plate; at
    the goal b = 0 exactly when q_pan = 0, so the camera reaches the goal pose.
    With ``pan_gain`` = 0 the pan is held (q̇_pan = 0) and the camera turns with
    the base. ``parked``: the base is within the parking radius of its goal
    position, and turns in place, (v, ω) = ``polar_law`` at ρ = 0 = (0, −k_β β)
    with β = wrap(θ* − θ): at ρ of the order of the estimate's noise, α (the
    bearing of a goal millimetres away) is noise, and ω = k_α α would chatter;
    the pan's task is then the camera heading, q̇_pan = −ω − k_pan e_φ.

    ``law`` "redundancy": the camera error e → ``redundancy_law`` (v, ω, q̇_pan)
    = −λ J⁻¹ e (d ≠ 0): the camera's (x, y, φ) are controlled, the base's
    heading is not.

    Returns:
        (command (3,) (v, ω, q̇_pan), error (3,) e, polar (3,) (ρ, α, β) (zeros
        for "redundancy"), the camera twist (6,) (v, ω) in C that the command
        gives).
    """
    x, y, phi = camera_pose
    xg, yg, phig = camera_goal
    error = np.array([x - xg, y - yg, wrap_angle(phi - phig)])
    theta = phi - pan
    polar = np.zeros(3)
    if law == "polar":
        polar[:] = base_polar_coordinates(camera_pose, camera_goal, pan, d)
        v, omega = (polar_law(0.0, 0.0, wrap_angle(phig - theta), *polar_gains)
                    if parked else polar_law(*polar, *polar_gains))
        # Parked, the pan brings the camera's heading to the goal's (centring
        # the plate from a base millimetres off its goal would not).
        pan_error = error[2] if parked else bearing
        command = np.array([v, omega, -omega - pan_gain * pan_error if pan_gain > 0.0
                            else 0.0])
    else:
        command = np.array(redundancy_law(error, gain, d, theta=theta, pan=pan))
    # (ẋ_C, ẏ_C, φ̇) in W, then expressed in C (z_C = (cos φ, sin φ, 0), x_C =
    # (sin φ, −cos φ, 0), y_C = −z_W).
    xdot, ydot, phidot = camera_point_jacobian(theta, pan, d) @ command
    c, s = math.cos(phi), math.sin(phi)
    R_WC = np.array([[s, 0.0, c], [-c, 0.0, s], [0.0, -1.0, 0.0]])
    twist = np.concatenate([R_WC.T @ [xdot, ydot, 0.0], R_WC.T @ [0.0, 0.0, phidot]])
    return command, error, polar, twist
