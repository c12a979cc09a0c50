"""Joint-space visual servoing (34.5.1, 34.9): from a camera twist or a feature
error to joint velocities q̇ (layer 2, numpy only).

Two ways to drive an arm (34.9):

* through the camera twist: v_c = −λ L̂⁺ e (34.5), then q̇ = J⁺ v_c with J the
  6×n Jacobian of the camera frame in the library's (v, ω) order, expressed in
  the camera frame (``joint_velocity_from_twist``);
* directly: q̇ = −Ĵ_s⁺ (λ e + ∂ê/∂t) with J_s = L_s ᶜX_N J(q) (34.35, 34.38;
  ∂ê/∂t optional) (``feature_jacobian``, ``direct_joint_law``).

The two differ as soon as Ĵ_s⁺ ≠ J⁺ L̂⁺ (the chapter, end of 34.9: through (34.5)
‖v_c‖ is minimal, through (34.38) ‖q̇‖ is), e.g. when J is singular but J_s is
not. Both use the damped least-squares inverse below, and both take an optional
secondary task, projected onto the null space of the primary one
(gradient projection, 34.5.1): q̇ = J⁺ ẋ + (I − J⁺J)(−k ∇h). The secondary term
only acts where J has a null space (a redundant arm, a task with fewer than n rows
of full rank, or a rank-deficient J); it never changes J q̇.

Every function broadcasts over leading batch axes and never returns NaN or inf: a
non-finite input gives zeros and ``valid = False``.
"""

import typing

import numpy as np

from drake_vs.checks import check_non_negative
from drake_vs.control.law import DEFAULT_RCOND, reduced_svd


class DampedInverse(typing.NamedTuple):
    """The result of ``damped_pseudo_inverse``.

    Attributes:
        pinv: (..., n, m) the damped pseudo-inverse J⁺_μ (zeros where not valid).
        singular_values: (..., min(m, n)) σ of J, largest first (zeros where not
            valid).
        damping: (...,) the μ actually applied (0 where the adaptive rule left J
            undamped).
        valid: (...,) False where J had a non-finite entry.
    """

    pinv: np.ndarray
    singular_values: np.ndarray
    damping: np.ndarray
    valid: np.ndarray


class JointVelocity(typing.NamedTuple):
    """The result of ``joint_velocity_from_twist`` / ``direct_joint_law``.

    Attributes:
        joint_velocity: (..., n) q̇ (zeros where not valid).
        singular_values: (..., min(m, n)) σ of the task Jacobian, largest first.
        damping: (...,) the μ applied.
        valid: (...,) False where an input was not finite.
    """

    joint_velocity: np.ndarray
    singular_values: np.ndarray
    damping: np.ndarray
    valid: np.ndarray


def adaptive_damping(sigma_min, damping, singular_threshold):
    """μ(σ_min): the damping of the adaptive variant (Nakamura & Hanafusa 1986,
    Chiaverini 1997 use this shape).

    μ² = μ_max² (1 − (σ_min/ε)²) for σ_min < ε and μ = 0 above: no damping, hence
    the exact pseudo-inverse, away from singularities; full damping μ_max at an
    exact singularity; continuous in between. With ε = 0 the damping is the
    constant μ_max (plain damped least squares).

    Args:
        sigma_min: (...,) smallest singular value.
        damping: μ_max ≥ 0.
        singular_threshold: ε ≥ 0.
    """
    sigma_min = np.asarray(sigma_min, dtype=float)
    mu_max = float(damping)
    eps = float(singular_threshold)
    if eps <= 0.0:
        return np.full(sigma_min.shape, mu_max)
    ratio = np.clip(sigma_min / eps, 0.0, 1.0)
    return mu_max * np.sqrt(1.0 - ratio * ratio)


def _check_damping(damping, singular_threshold):
    check_non_negative("damping", damping)
    check_non_negative("singular_threshold", singular_threshold)


def _damped_from_svd(U, sv, Vt, damping, singular_threshold, rcond):
    """J⁺_μ, μ and the mask of kept singular values, from J's reduced SVD."""
    finite = np.isfinite(sv).all(axis=-1)
    sv = np.where(finite[..., None], sv, 0.0)
    keep = sv > rcond * sv[..., :1]  # Nothing kept for a zero J.
    mu = adaptive_damping(sv[..., -1], damping, singular_threshold)
    mu2 = (mu * mu)[..., None]
    denom = np.where(keep, sv * sv + mu2, 1.0)
    factor = np.where(keep, sv / denom, 0.0)  # σ/(σ² + μ²) ≤ 1/(2μ)
    pinv = np.swapaxes(Vt, -1, -2) @ (factor[..., :, None] * np.swapaxes(U, -1, -2))
    return pinv, sv, mu, keep, finite


def damped_pseudo_inverse(J, damping, rcond=DEFAULT_RCOND, *, singular_threshold=0.0):
    """Damped least-squares inverse J⁺_μ = Jᵀ(JJᵀ + μ²I)⁻¹, through the SVD.

    Each singular value σ of J is inverted as σ/(σ² + μ²) instead of 1/σ, so
    ‖J⁺_μ‖ ≤ 1/(2μ) however close J is to singular (the price: J J⁺_μ ≠ I, the
    task is realised only approximately where μ > 0). Singular values below
    rcond × σ_max are dropped, as ``law.pseudo_inverse`` does; with μ = 0 the
    result is the Moore–Penrose pseudo-inverse.

    With ``singular_threshold`` ε > 0 the damping is adaptive
    (``adaptive_damping``): μ = 0 while σ_min ≥ ε and
    μ² = μ_max² (1 − (σ_min/ε)²) below, so a well-conditioned J gets its exact
    pseudo-inverse and the damping grows continuously to μ_max at a singularity.
    The same μ is applied to every singular value (not only to the smallest, as
    Chiaverini's selective variant does): simpler, and still bounded.

    Args:
        J: (..., m, n) matrices.
        damping: μ (the constant damping), or μ_max when ``singular_threshold`` > 0.
        rcond: singular values below rcond × σ_max are treated as zero.
        singular_threshold: ε of the adaptive rule; 0 for constant damping.

    Returns:
        DampedInverse(pinv (..., n, m), singular_values, damping, valid). A J with a
        non-finite entry gives pinv = 0, singular values 0, valid False.
    """
    _check_damping(damping, singular_threshold)
    J = np.asarray(J, dtype=float)
    U, sv, Vt = reduced_svd(J)
    pinv, sv, mu, _, finite = _damped_from_svd(
        U, sv, Vt, damping, singular_threshold, rcond)
    return DampedInverse(pinv, sv, mu, finite)


def null_space_projection(J, J_pinv):
    """Returns P = I − J⁺J (..., n, n): J P = 0 when J⁺ is the pseudo-inverse of J.

    With a damped J⁺_μ (μ > 0), P is not an exact projector; the functions below
    build P from the undamped pseudo-inverse for that reason.
    """
    J = np.asarray(J, dtype=float)
    J_pinv = np.asarray(J_pinv, dtype=float)
    n = J.shape[-1]
    return np.eye(n) - J_pinv @ J


def scale_to_velocity_limits(qdot, lower, upper):
    """Scales q̇ uniformly, keeping its direction, so that lower ≤ q̇ ≤ upper.

    The scale is s = min(1, min_i limit_i / q̇_i), with limit_i the bound on the
    side q̇_i points to, so the tightest joint meets its limit exactly and J q̇ stays
    parallel to the requested task velocity. Infinite limits do not constrain.

    Args:
        qdot: (..., n) joint velocities.
        lower, upper: (n,) (or broadcastable) velocity limits with
            lower ≤ 0 ≤ upper.

    Returns:
        (qdot_scaled, scale): (..., n) and (...,) with scale in [0, 1]; a q̇ with a
        non-finite entry gives zeros and scale 0.
    """
    qdot = np.asarray(qdot, dtype=float)
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    if np.any(lower > 0.0) or np.any(upper < 0.0) or np.any(np.isnan(lower)) \
            or np.any(np.isnan(upper)):
        raise ValueError("velocity limits must satisfy lower ≤ 0 ≤ upper")
    finite = np.isfinite(qdot).all(axis=-1)
    q = np.where(finite[..., None], qdot, 0.0)
    bound = np.where(q > 0.0, upper, np.where(q < 0.0, lower, np.inf))
    safe_q = np.where(q != 0.0, q, 1.0)
    with np.errstate(over="ignore"):  # A huge ratio (tiny q̇_i) is no constraint.
        ratio = np.where(q != 0.0, bound / safe_q, np.inf)  # ≥ 0 by the sign checks.
    scale = np.minimum(1.0, np.min(ratio, axis=-1, initial=np.inf))
    scale = np.where(finite, scale, 0.0)
    return q * scale[..., None], scale


def joint_limit_avoidance_gradient(q, lower, upper):
    """∇h of the joint-limit cost h(q) = ½ Σ_i ((q_i − q̄_i)/(q_max,i − q_min,i))².

    q̄ is the middle of each joint's range. This is Liégeois's (1977) cost, the
    classical choice for gradient projection, without his 1/n factor (it would
    only rescale the gain). ∇h_i = (q_i − q̄_i)/Δq_i², so −k ∇h pushes each joint
    towards the middle of its range, harder for joints with a short range.
    Joints with an infinite (or empty) range and non-finite q_i get 0.

    Args:
        q: (..., n) joint positions.
        lower, upper: (n,) (or broadcastable) position limits.

    Returns:
        (..., n) the gradient.
    """
    q = np.asarray(q, dtype=float)
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    with np.errstate(invalid="ignore", over="ignore"):
        span = upper - lower
        usable = np.isfinite(span) & (span > 0.0) & np.isfinite(q)
        safe_span = np.where(usable, span, 1.0)
        middle = np.where(usable, 0.5 * (upper + lower), 0.0)
        return np.where(usable, (np.where(usable, q, 0.0) - middle) / (safe_span ** 2), 0.0)


def _solve(J, xdot, damping, singular_threshold, rcond, secondary, secondary_gain):
    """q̇ = J⁺_μ ẋ + (I − J⁺J)(−k secondary), with I − J⁺J from the undamped J⁺."""
    _check_damping(damping, singular_threshold)
    J = np.asarray(J, dtype=float)
    xdot = np.asarray(xdot, dtype=float)
    U, sv, Vt = reduced_svd(J)
    pinv, sv, mu, keep, finite = _damped_from_svd(
        U, sv, Vt, damping, singular_threshold, rcond)
    finite = finite & np.isfinite(xdot).all(axis=-1)
    x = np.where(finite[..., None], xdot, 0.0)
    qdot = (pinv @ x[..., None])[..., 0]
    if secondary is not None and secondary_gain != 0.0:
        g = np.asarray(secondary, dtype=float)
        finite = finite & np.isfinite(g).all(axis=-1) & np.isfinite(secondary_gain)
        g = np.where(np.isfinite(g), g, 0.0)
        # P = I − V_r V_rᵀ: the exact projector onto the null space of J (rank r),
        # whatever the damping, so that J P = 0 and the primary task is untouched.
        V_r = np.swapaxes(Vt, -1, -2) * keep[..., None, :]
        z = -float(secondary_gain) * g
        z = np.broadcast_to(z, qdot.shape)
        qdot = qdot + z - (V_r @ (np.swapaxes(V_r, -1, -2) @ z[..., None]))[..., 0]
    qdot = np.where(finite[..., None] & np.isfinite(qdot), qdot, 0.0)
    mu = np.where(finite, mu, float(damping))
    return JointVelocity(qdot, sv, mu, finite)


def joint_velocity_from_twist(J_vw, v_c, *, damping, singular_threshold=0.0,
                              rcond=DEFAULT_RCOND, secondary=None, secondary_gain=1.0):
    """q̇ = J⁺ v_c + (I − J⁺J)(−k ∇h): the joint velocity realising a camera twist.

    Args:
        J_vw: (..., m, n) the camera-frame Jacobian in the library's (v, ω) row
            order, expressed in the camera frame (Drake's J_WC_C with its halves
            swapped by ``spatial.reorder_twist(J, axis=-2)``); m = 6, or fewer rows
            for a partial task.
        v_c: (..., m) the camera twist (v, ω) in the camera frame.
        damping, singular_threshold, rcond: see ``damped_pseudo_inverse``.
        secondary: optional (..., n) ∇h of a secondary cost (e.g.
            ``joint_limit_avoidance_gradient``), projected onto the null space of J.
        secondary_gain: k ≥ 0 of the secondary task.

    Returns:
        JointVelocity(joint_velocity, singular_values, damping, valid).
    """
    return _solve(J_vw, v_c, damping, singular_threshold, rcond, secondary, secondary_gain)


def feature_jacobian(L_s, V_CN, J_N):
    """J_s = L_s ᶜX_N J(q) (34.35): the feature Jacobian of an eye-in-hand system.

    Args:
        L_s: (..., k, 6) interaction matrix (columns in (v, ω) order).
        V_CN: (..., 6, 6) twist transform ᶜX_N from the end-effector frame N to the
            camera frame C: ``spatial.twist_transform(R_CN, p_CN)``, with X_CN the
            pose of N in C (constant for a camera rigidly mounted on N).
        J_N: (..., 6, n) the robot Jacobian of frame N, in (v, ω) order, expressed
            in N.

    Returns:
        (..., k, n) J_s, so that ṡ = J_s q̇ for a static target.

    The Jacobian of the camera frame itself, expressed in C, is already ᶜX_N J_N:
    with it pass ``V_CN = np.eye(6)``.
    """
    return np.asarray(L_s, dtype=float) @ np.asarray(V_CN, dtype=float) @ np.asarray(
        J_N, dtype=float)


def direct_joint_law(J_s_hat, e, gain, *, damping, singular_threshold=0.0,
                     rcond=DEFAULT_RCOND, secondary=None, secondary_gain=1.0,
                     error_time_derivative=None):
    """q̇ = −Ĵ_s⁺ (λ e + ∂ê/∂t) (34.38, its ∂e/∂t term the feed-forward of a
    moving target or a planned s*(t)), plus an optional secondary task in the
    null space of Ĵ_s (which exists when k < n or Ĵ_s loses rank).

    Args:
        J_s_hat: (..., k, n) estimated feature Jacobian (``feature_jacobian``).
        e: (..., k) the error s − s*.
        gain: λ (scalar or (...,)).
        damping, singular_threshold, rcond: see ``damped_pseudo_inverse``.
        secondary, secondary_gain: see ``joint_velocity_from_twist``.
        error_time_derivative: (..., k) ∂ê/∂t, or None for none (34.38 without
            the term); a non-finite one gives q̇ = 0 and ``valid`` False.

    Returns:
        JointVelocity(joint_velocity, singular_values, damping, valid); the
        singular values are those of Ĵ_s.
    """
    e = np.asarray(e, dtype=float)
    gain = np.asarray(gain, dtype=float)
    xdot = -gain[..., None] * e
    if error_time_derivative is not None:
        xdot = xdot - np.asarray(error_time_derivative, dtype=float)
    return _solve(J_s_hat, xdot, damping, singular_threshold, rcond,
                  secondary, secondary_gain)
