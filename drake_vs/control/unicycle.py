"""The non-holonomic wheeled base of 34.10: its kinematics, the polar law that
parks it at any pose, and the redundancy law of a base carrying a pan camera on
an offset axis (layer 2, plain numpy).

The unicycle (a differential-drive base, the frame B at the wheel axle's
midpoint, x_B forward):

    ẋ = v cos θ,   ẏ = v sin θ,   θ̇ = ω,                                  (U)

with the non-holonomic constraint ẋ sin θ − ẏ cos θ = 0 (no sideways slip).
Brockett's condition (1983) says no continuous time-invariant state feedback
stabilises (U) at a pose: the map (x, y, θ, v, ω) ↦ (ẋ, ẏ, θ̇) does not reach
(0, ε, 0). 34.10 gives the two ways out used here: a feedback that is
discontinuous at the goal (the polar law), or a redundant camera mount that
makes the controlled point holonomic (the pan joint on an axis offset by d ≠ 0).
"""

import math

import numpy as np

from drake_vs.checks import check_finite, check_positive, check_shape

__all__ = [
    "check_drive",
    "camera_point_jacobian",
    "check_polar_gains",
    "polar_coordinates",
    "polar_law",
    "redundancy_law",
    "unicycle_step",
    "wrap_angle",
]


def wrap_angle(angle):
    """``angle`` [rad] (a number or an array) wrapped into (−π, π]."""
    wrapped = np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2.0 * np.pi)
    return float(wrapped) if np.ndim(wrapped) == 0 else wrapped


def unicycle_step(x, y, theta, v, omega, dt):
    """The pose after ``dt`` seconds of (U) with (v, ω) held: the exact solution.

    With θ(t) = θ + ωt the position integrates in closed form (an arc of radius
    v/ω, a segment for ω = 0); written with sinc it has no division by ω:

        x⁺ = x + v dt · sinc(ω dt / 2) · cos(θ + ω dt / 2)
        y⁺ = y + v dt · sinc(ω dt / 2) · sin(θ + ω dt / 2)
        θ⁺ = θ + ω dt                    (not wrapped)

    where sinc(u) = sin(u)/u (the chord of the arc is 2 (v/ω) sin(ω dt / 2), along
    the mean heading).

    Args:
        x, y [m], theta [rad]: the start pose.
        v [m/s], omega [rad/s]: the commands, held over the step.
        dt [s]: the step, ≥ 0.

    Returns:
        (x, y, theta) after ``dt``.
    """
    x, y, theta = (check_finite(f"unicycle_step {n}", a)
                   for n, a in (("x", x), ("y", y), ("theta", theta)))
    v = check_finite("unicycle_step v", v)
    omega = check_finite("unicycle_step omega", omega)
    dt = check_finite("unicycle_step dt", dt)
    if dt < 0.0:
        raise ValueError(f"unicycle_step dt: must be ≥ 0, got {dt!r}")
    half = 0.5 * omega * dt
    chord = v * dt * float(np.sinc(half / math.pi))  # np.sinc(u) = sin(πu)/(πu).
    heading = theta + half
    return (x + chord * math.cos(heading), y + chord * math.sin(heading),
            theta + 2.0 * half)


def polar_coordinates(x, y, theta, goal):
    """(ρ, α, β) of the unicycle at (x, y, θ) relative to the goal pose ``goal`` =
    (x*, y*, θ*): the polar representation of Aicardi, Casalino, Bicchi and
    Balestrino, "Closed loop steering of unicycle-like vehicles via Lyapunov
    techniques", IEEE Robotics & Automation Magazine 2(1), 1995 (the form of
    Siegwart & Nourbakhsh, Introduction to Autonomous Mobile Robots, §3.6.2.4).

    With (Δx, Δy) the vector from the robot to the goal expressed in the goal's
    frame and θ_r = θ − θ* the heading relative to the goal's:

        ρ = ‖(Δx, Δy)‖,   α = atan2(Δy, Δx) − θ_r,   β = −θ_r − α,

    both angles wrapped into (−π, π]. α is the bearing of the goal seen from the
    robot, β the angle (from the goal's x axis) of the line the robot reaches the
    goal along; at the goal pose ρ = α = β = 0. The change of coordinates is
    singular at ρ = 0 (α is then undefined): there this returns α = 0 and
    β = wrap(θ* − θ), the heading still to turn.

    Args:
        x, y [m], theta [rad]: the robot's pose B in the world.
        goal: (3,) the goal pose (x*, y*, θ*) in the world.

    Returns:
        (rho, alpha, beta), floats.
    """
    xg, yg, thg = check_shape("polar_coordinates goal", goal, (3,))
    dx_w, dy_w = xg - check_finite("polar_coordinates x", x), yg - check_finite(
        "polar_coordinates y", y)
    c, s = math.cos(thg), math.sin(thg)
    dx, dy = c * dx_w + s * dy_w, -s * dx_w + c * dy_w  # R(θ*)ᵀ (p* − p).
    theta_r = check_finite("polar_coordinates theta", theta) - thg
    rho = math.hypot(dx, dy)
    alpha = wrap_angle(math.atan2(dy, dx) - theta_r) if rho > 0.0 else 0.0
    beta = wrap_angle(-theta_r - alpha)
    return rho, alpha, beta


def check_drive(name, *, wheel_radius, axle_width, max_wheel_speed, max_pan_rate):
    """The wheels and limits of a unicycle base with a pan joint, checked once for
    every system that takes them (``name`` prefixes each error): (r, b, the
    largest wheel speed, the largest pan rate), the limits > 0 or inf."""
    return (check_positive(f"{name} wheel_radius", wheel_radius),
            check_positive(f"{name} axle_width", axle_width),
            check_positive(f"{name} max_wheel_speed", max_wheel_speed, allow_inf=True),
            check_positive(f"{name} max_pan_rate", max_pan_rate, allow_inf=True))


def check_polar_gains(k_rho, k_alpha, k_beta, *, strong=True):
    """Checks the gains of ``polar_law`` and returns them as floats.

    Under v = k_ρ ρ, ω = k_α α + k_β β the polar coordinates evolve as

        ρ̇ = −k_ρ ρ cos α,   α̇ = k_ρ sin α − k_α α − k_β β,   β̇ = −k_ρ sin α,

    whose linearisation at 0, (α̇, β̇) = [[k_ρ − k_α, −k_β], [−k_ρ, 0]] (α, β),
    ρ̇ = −k_ρ ρ, is exponentially stable exactly when

        k_ρ > 0,   k_β < 0,   k_α − k_ρ > 0

    (trace k_ρ − k_α < 0, determinant −k_β k_ρ > 0). With ``strong`` the
    strong-stability condition of Siegwart & Nourbakhsh (§3.6.2.4) is also
    required:

        k_α + (5/3) k_β − (2/π) k_ρ > 0,

    under which α never leaves (−π/2, π/2] once in it, so the robot never has to
    change its direction of travel on the way.

    Raises:
        ValueError: naming the gain (``k_rho``, ``k_beta``, ``k_alpha``) whose
            condition fails.
    """
    k_rho = check_finite("polar_law k_rho", k_rho)
    k_alpha = check_finite("polar_law k_alpha", k_alpha)
    k_beta = check_finite("polar_law k_beta", k_beta)
    if not k_rho > 0.0:
        raise ValueError(f"polar_law k_rho: must be > 0, got {k_rho:g}")
    if not k_beta < 0.0:
        raise ValueError(f"polar_law k_beta: must be < 0, got {k_beta:g}")
    if not k_alpha - k_rho > 0.0:
        raise ValueError(f"polar_law k_alpha: must be > k_rho = {k_rho:g} (local "
                         f"stability), got {k_alpha:g}")
    if strong and not k_alpha + 5.0 / 3.0 * k_beta - 2.0 / math.pi * k_rho > 0.0:
        raise ValueError(
            f"polar_law k_alpha: must be > (2/π) k_rho − (5/3) k_beta = "
            f"{2.0 / math.pi * k_rho - 5.0 / 3.0 * k_beta:g} (strong stability), "
            f"got {k_alpha:g}")
    return k_rho, k_alpha, k_beta


def polar_law(rho, alpha, beta, k_rho, k_alpha, k_beta, *, strong=True):
    """(v, ω) of the polar law (Aicardi et al. 1995; Astolfi, "Exponential
    stabilization of a wheeled mobile robot via discontinuous control", J. Dyn.
    Sys. Meas. Control 121, 1999), which brings the unicycle to the goal pose from
    any start:

        v = k_ρ ρ,   ω = k_α α + k_β β                 (α in (−π/2, π/2]: forwards)
        v = −k_ρ ρ,  ω = k_α α' + k_β β',  α' = wrap(α + π), β' = wrap(β + π)
                                                           (otherwise: backwards)

    (the backward case is the forward law for the robot turned by π, which sees
    the goal at α' in (−π/2, π/2]). The feedback is smooth in (x, y, θ) away from
    ρ = 0 and discontinuous at the goal, where the polar change of coordinates is
    singular: that is how it escapes Brockett's condition, which rules out only
    continuous time-invariant feedback. The choice of direction adds a second
    switch, on |α| = π/2, which a trajectory does not cross under the
    strong-stability condition (α, and α' backwards, stays in (−π/2, π/2]):
    the robot keeps the direction it started with. At ρ = 0 exactly (the goal's position
    reached, or started at) it turns in place, (v, ω) = (0, −k_β β) with
    β = θ* − θ there (``polar_coordinates``), which keeps ρ = 0. The gains
    must satisfy ``check_polar_gains`` (k_ρ > 0, k_β < 0, k_α > k_ρ, and with
    ``strong`` k_α + (5/3) k_β − (2/π) k_ρ > 0); then ρ, α, β → 0 exponentially,
    near the goal with the eigenvalues of [[k_ρ − k_α, −k_β], [−k_ρ, 0]] and −k_ρ.

    Args:
        rho [m], alpha, beta [rad]: from ``polar_coordinates``.
        k_rho, k_alpha, k_beta: the gains.

    Returns:
        (v [m/s], omega [rad/s]).
    """
    k_rho, k_alpha, k_beta = check_polar_gains(k_rho, k_alpha, k_beta, strong=strong)
    rho = check_finite("polar_law rho", rho)
    if rho < 0.0:
        raise ValueError(f"polar_law rho: must be ≥ 0, got {rho:g}")
    alpha = wrap_angle(check_finite("polar_law alpha", alpha))
    beta = wrap_angle(check_finite("polar_law beta", beta))
    if rho == 0.0:
        return 0.0, -k_beta * beta
    if -math.pi / 2 < alpha <= math.pi / 2:
        return k_rho * rho, k_alpha * alpha + k_beta * beta
    return (-k_rho * rho,
            k_alpha * wrap_angle(alpha + math.pi) + k_beta * wrap_angle(beta + math.pi))


def camera_point_jacobian(theta, pan, d, *, camera_offset=0.0):
    """J with (ẋ_C, ẏ_C, φ̇) = J (v, ω, q̇_pan): the camera point's planar velocity
    and the camera heading rate of a unicycle carrying a pan joint.

    The pan axis is vertical through P = B + d x_B (d [m] ahead of the wheel axle's
    midpoint B, negative behind); the camera point C is ``camera_offset`` = l
    ahead of the axis along the pan direction φ = θ + q_pan. So

        p_C = p_B + d (cos θ, sin θ) + l (cos φ, sin φ),

    and differentiating with (U):

            ⎡ cos θ   −d sin θ − l sin φ   −l sin φ ⎤
        J = ⎢ sin θ    d cos θ + l cos φ    l cos φ ⎥ .
            ⎣   0              1               1    ⎦

    det J = d. Proof: subtracting the third column from the second leaves
    (−d sin θ, d cos θ, 0); expanding along the last row (0, 0, 1) then gives
    cos θ · d cos θ + d sin θ · sin θ = d. So J is invertible exactly when d ≠ 0,
    whatever θ, q_pan and l: with the axis on the axle (d = 0) the point P cannot
    move sideways (the non-holonomic constraint), and with d ≠ 0 rotating the base
    moves P sideways while the pan joint cancels that rotation for the camera:
    the camera is then a holonomic (x, y, φ) "free-flying" planar camera.

    Args:
        theta [rad]: the base heading.
        pan [rad]: the pan joint angle q_pan.
        d [m]: the pan axis' offset along x_B.
        camera_offset [m]: l, the camera point's offset from the pan axis.

    Returns:
        (3, 3) J.
    """
    theta = check_finite("camera_point_jacobian theta", theta)
    phi = theta + check_finite("camera_point_jacobian pan", pan)
    d = check_finite("camera_point_jacobian d", d)
    l = check_finite("camera_point_jacobian camera_offset", camera_offset)
    c, s, cp, sp = math.cos(theta), math.sin(theta), math.cos(phi), math.sin(phi)
    return np.array([[c, -d * s - l * sp, -l * sp],
                     [s, d * c + l * cp, l * cp],
                     [0.0, 1.0, 1.0]])


def redundancy_law(camera_error, gain, d, *, theta, pan=0.0, camera_offset=0.0):
    """(v, ω, q̇_pan) that make the camera's planar pose error decrease as
    ė = −λ e (the law v_c = −λ L̂⁺ e of 34.5 with the base's redundancy used, 34.10).

    ``camera_error`` is e = (x_C − x_C*, y_C − y_C*, wrap(φ − φ*)), the camera
    point's position and heading minus the goal's (in the world). The commands are

        (v, ω, q̇_pan) = −λ J⁻¹ e,     J = camera_point_jacobian(θ, q_pan, d, l),

    so that (ẋ_C, ẏ_C, φ̇) = J (v, ω, q̇_pan) = −λ e: every component of e decays
    as exp(−λt) in continuous time. Only the camera is controlled: the base's
    own pose (where B ends up, its heading θ) is whatever the three camera tasks
    leave it, not regulated. J⁻¹ exists exactly when d ≠ 0 (det J = d).

    Args:
        camera_error: (3,) e.
        gain: λ > 0 [1/s].
        d [m]: the pan axis' offset, ≠ 0.
        theta [rad], pan [rad]: the base heading and pan angle now.
        camera_offset [m]: as camera_point_jacobian.

    Returns:
        (v [m/s], omega [rad/s], pan_rate [rad/s]).

    Raises:
        ValueError: ``d`` = 0 (J singular), a gain ≤ 0, a malformed error.
    """
    e = check_shape("redundancy_law camera_error", camera_error, (3,)).copy()
    e[2] = wrap_angle(e[2])
    gain = check_positive("redundancy_law gain", gain)
    d = check_finite("redundancy_law d", d)
    if d == 0.0:
        raise ValueError("redundancy_law d: must be non-zero (the pan axis on the "
                         "wheel axle makes det J = d = 0: the camera cannot move "
                         "sideways), got 0")
    J = camera_point_jacobian(theta, pan, d, camera_offset=camera_offset)
    v, omega, pan_rate = np.linalg.solve(J, -gain * e)
    return float(v), float(omega), float(pan_rate)
