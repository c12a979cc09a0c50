"""SE(3) helpers: the one place where the library's frame and twist conventions live.

A camera twist here is the chapter's ``v_c = (v, ω)``: linear velocity first, then
angular velocity, both expressed in the camera frame. Drake's ``SpatialVelocity`` and
``CalcJacobianSpatialVelocity`` put the angular part first; ``reorder_twist`` is the
only place that swaps the halves.

Poses in this layer are 4×4 homogeneous matrices (``X_AB`` maps coordinates in B to
coordinates in A). Every function broadcasts over leading batch axes.
"""

import math

import numpy as np

# Below this angle the closed forms of sin(θ)/θ and friends lose digits; their Taylor
# series are exact to machine precision there.
_SMALL_ANGLE = 1e-4
# (θ − sin θ)/θ³ cancels badly for longer: below this its series (to θ⁶) is used.
_SERIES_ANGLE = 1e-2


def skew(w):
    """Returns [w]×, the 3×3 cross-product matrix of ``w`` (shape (..., 3))."""
    w = np.asarray(w, dtype=float)
    S = np.zeros(w.shape[:-1] + (3, 3))
    S[..., 0, 1] = -w[..., 2]
    S[..., 0, 2] = w[..., 1]
    S[..., 1, 0] = w[..., 2]
    S[..., 1, 2] = -w[..., 0]
    S[..., 2, 0] = -w[..., 1]
    S[..., 2, 1] = w[..., 0]
    return S


def reorder_twist(a, axis=-1):
    """Swaps the two 3-blocks of a 6-vector (or of the rows of a 6×n Jacobian).

    Converts between the chapter's (v, ω) order and Drake's (ω, v) order; it is its
    own inverse. Use ``axis=-2`` for the rows of a Jacobian.
    """
    a = np.asarray(a)
    if a.shape[axis] != 6:
        raise ValueError(f"reorder_twist: axis {axis} has size {a.shape[axis]}, not 6")
    return np.roll(a, 3, axis=axis)


def twist_from_spatial_velocity(V):
    """Returns the (v, ω) 6-vector of a Drake ``SpatialVelocity``."""
    return np.concatenate([V.translational(), V.rotational()])


def spatial_velocity_from_twist(v_c):
    """Returns a Drake ``SpatialVelocity`` from a (v, ω) 6-vector."""
    from pydrake.multibody.math import SpatialVelocity

    v_c = np.asarray(v_c, dtype=float)
    return SpatialVelocity(w=v_c[3:], v=v_c[:3])


def _angle_functions_scalar(theta):
    """_angle_functions for one float: the unbatched fast path."""
    t2 = theta * theta
    msinc = (1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0 - t2 * t2 * t2 / 362880.0
             if theta < _SERIES_ANGLE else (theta - math.sin(theta)) / (t2 * theta))
    if theta < _SMALL_ANGLE:
        return 1.0 - t2 / 6.0, 0.5 - t2 / 24.0, msinc
    half_sinc = math.sin(0.5 * theta) / theta
    return math.sin(theta) / theta, 2.0 * half_sinc * half_sinc, msinc


def _skew_scalar(x, y, z):
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def _angle_functions(theta):
    """Returns sin(θ)/θ, (1 − cos θ)/θ², (θ − sin θ)/θ³, stable at θ → 0."""
    theta = np.asarray(theta, dtype=float)
    small = theta < _SMALL_ANGLE
    t = np.where(small, 1.0, theta)  # Keeps the unused branch free of 0/0.
    t2 = theta * theta
    sinc = np.where(small, 1.0 - t2 / 6.0, np.sin(t) / t)
    half_sinc = np.sin(0.5 * t) / t  # 1 − cos θ = 2 sin²(θ/2), without cancellation.
    mcosc = np.where(small, 0.5 - t2 / 24.0, 2.0 * half_sinc * half_sinc)
    msinc = np.where(
        theta < _SERIES_ANGLE,
        1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0 - t2 * t2 * t2 / 362880.0,
        (t - np.sin(t)) / (t * t * t))
    return sinc, mcosc, msinc


def angle_functions(theta):
    """sin(θ)/θ, (1 − cos θ)/θ², (θ − sin θ)/θ³ of angles θ (...,), stable at
    θ → 0: the coefficients of W and W² in exp([w]×) (Rodrigues) and in the
    translation matrix of ``se3_exp``, for code that writes those products out."""
    return _angle_functions(theta)


def rotation_from_theta_u(theta_u):
    """Returns R = exp([θu]×) (Rodrigues) for θu of shape (..., 3)."""
    w = np.asarray(theta_u, dtype=float)
    if w.shape == (3,):
        sinc, mcosc, _ = _angle_functions_scalar(math.sqrt(w @ w))
        W = _skew_scalar(*w)
        return np.eye(3) + sinc * W + mcosc * (W @ W)
    theta = np.linalg.norm(w, axis=-1)
    sinc, mcosc, _ = _angle_functions(theta)
    W = skew(w)
    return (
        np.eye(3)
        + sinc[..., None, None] * W
        + mcosc[..., None, None] * (W @ W)
    )


def theta_u_from_rotation(R):
    """Returns θu (shape (..., 3), θ ∈ [0, π]) with exp([θu]×) = R.

    Near θ = π the antisymmetric part of R vanishes, so the axis is taken from the
    symmetric part (R + Rᵀ)/2 − cos θ I = (1 − cos θ) u uᵀ instead, with its sign
    fixed by what is left of the antisymmetric part.
    """
    R = np.asarray(R, dtype=float)
    if R.shape == (3, 3):
        a = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
        c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
        if c >= -0.9:
            theta = math.atan2(0.5 * math.sqrt(a @ a), min(1.0, c))
            return a / (2.0 * _angle_functions_scalar(theta)[0])
    a = np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0],
         R[..., 1, 0] - R[..., 0, 1]],
        axis=-1,
    )  # a = 2 sin(θ) u
    s = 0.5 * np.linalg.norm(a, axis=-1)
    c = 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0)
    theta = np.arctan2(s, np.clip(c, -1.0, 1.0))
    sinc, _, _ = _angle_functions(theta)
    regular = a / (2.0 * sinc[..., None])

    near_pi = c < -0.9  # sin θ < 0.44: the symmetric part gives the better axis.
    if not np.any(near_pi):
        return regular
    sym = 0.5 * (R + np.swapaxes(R, -1, -2)) - c[..., None, None] * np.eye(3)
    sym = sym / np.maximum(1.0 - c, 1e-300)[..., None, None]  # = u uᵀ
    diag = np.diagonal(sym, axis1=-2, axis2=-1)
    col = np.argmax(diag, axis=-1)
    u = np.take_along_axis(sym, col[..., None, None], axis=-1)[..., 0]
    u = u / np.sqrt(np.maximum(np.take_along_axis(diag, col[..., None], axis=-1), 1e-300))
    sign = np.where(np.sum(u * a, axis=-1) < 0.0, -1.0, 1.0)
    axis = u * sign[..., None]
    axis = axis / np.maximum(np.linalg.norm(axis, axis=-1, keepdims=True), 1e-300)
    from_sym = axis * theta[..., None]
    return np.where(near_pi[..., None], from_sym, regular)


def theta_u_interaction_matrix(theta_u):
    """Returns L_θu (34.21) for θu of ᶜ*R_c: d(θu)/dt = L_θu ω, with ω the camera's
    angular velocity expressed in the current camera frame C.

    L_θu = I + θ/2 [u]× + (1 − sinc θ / sinc²(θ/2)) [u]×². The chapter prints −θ/2,
    which is the derivative for a rotation perturbed on the other side; since
    ᶜ*R_c(t + dt) = ᶜ*R_c(t) exp([ω dt]×), the sign here is + (checked against finite
    differences in the tests, and ViSP's vpFeatureThetaU for cdRc agrees). Both
    signs give L_θu θu = θu, so the PBVS laws (34.23), (34.25) do not see it.
    Written with W = [θu]× so that it is smooth at θ = 0:
    L_θu = I + W/2 + ((1 − sinc θ / sinc²(θ/2)) / θ²) W².
    """
    w = np.asarray(theta_u, dtype=float)
    if w.shape == (3,):
        theta = math.sqrt(w @ w)
        if theta < _SMALL_ANGLE:
            coef = 1.0 / 12.0 + theta * theta / 720.0
        else:
            sinc_half = math.sin(0.5 * theta) / (0.5 * theta)
            coef = (1.0 - math.sin(theta) / theta / (sinc_half * sinc_half)) / (theta * theta)
        W = _skew_scalar(*w)
        return np.eye(3) + 0.5 * W + coef * (W @ W)
    theta = np.linalg.norm(w, axis=-1)
    small = theta < _SMALL_ANGLE
    t = np.where(small, 1.0, theta)
    sinc_t = np.sin(t) / t
    sinc_half = np.sin(0.5 * t) / (0.5 * t)
    coef = np.where(
        small,
        1.0 / 12.0 + theta * theta / 720.0,
        (1.0 - sinc_t / (sinc_half * sinc_half)) / (t * t),
    )
    W = skew(w)
    return np.eye(3) + 0.5 * W + coef[..., None, None] * (W @ W)


def twist_transform(R_AB, p_AB):
    """Returns the 6×6 twist transform V of (34.15) for the pose (R_AB, p_AB).

    V = [[R, [p]× R], [0, R]] maps a (v, ω) twist expressed in frame B to the same
    rigid motion's twist expressed in (and referred to the origin of) frame A.
    """
    R = np.asarray(R_AB, dtype=float)
    p = np.asarray(p_AB, dtype=float)
    V = np.zeros(R.shape[:-2] + (6, 6))
    V[..., :3, :3] = R
    V[..., :3, 3:] = skew(p) @ R
    V[..., 3:, 3:] = R
    return V


def homogeneous(R, p):
    """Returns the 4×4 matrix of the pose (R, p)."""
    R = np.asarray(R, dtype=float)
    p = np.asarray(p, dtype=float)
    X = np.zeros(R.shape[:-2] + (4, 4))
    X[..., :3, :3] = R
    X[..., :3, 3] = p
    X[..., 3, 3] = 1.0
    return X


def inverse_pose(X_AB):
    """Returns X_BA for a 4×4 rigid transform X_AB."""
    X_AB = np.asarray(X_AB, dtype=float)
    R_BA = np.swapaxes(X_AB[..., :3, :3], -1, -2)
    return homogeneous(R_BA, -(R_BA @ X_AB[..., :3, 3, None])[..., 0])


def pose_error(X_AB, X_AC):
    """(‖p_AB − p_AC‖ [m], the angle of R_BC [rad]) between two 4×4 poses of
    frames B and C in the same frame A: how far B is from where C is."""
    X_AB = np.asarray(X_AB, dtype=float)
    X_AC = np.asarray(X_AC, dtype=float)
    R_BC = np.swapaxes(X_AB[..., :3, :3], -1, -2) @ X_AC[..., :3, :3]
    angle = np.linalg.norm(theta_u_from_rotation(R_BC), axis=-1)
    return np.linalg.norm(X_AB[..., :3, 3] - X_AC[..., :3, 3], axis=-1), angle


def se3_exp(v_c, dt):
    """Returns the 4×4 exp(dt · v̂_c): the displacement of a frame moving with the
    constant body twist v_c = (v, ω) for dt seconds.

    A camera frame moving with v_c for dt goes from X_WC to X_WC · se3_exp(v_c, dt).
    Translation t = (I + (1 − cos θ)/θ² W + (θ − sin θ)/θ³ W²) v dt with W = [ω dt]×,
    the exact integral, not a first-order step.
    """
    v_c = np.asarray(v_c, dtype=float)
    if v_c.shape == (6,) and np.ndim(dt) == 0:
        return _se3_exp_single(v_c * float(dt))
    dt = np.asarray(dt, dtype=float)[..., None]
    v = v_c[..., :3] * dt
    w = v_c[..., 3:] * dt
    theta = np.linalg.norm(w, axis=-1)
    sinc, mcosc, msinc = _angle_functions(theta)
    W = skew(w)
    W2 = W @ W
    eye = np.eye(3)
    R = eye + sinc[..., None, None] * W + mcosc[..., None, None] * W2
    J = eye + mcosc[..., None, None] * W + msinc[..., None, None] * W2
    return homogeneous(R, (J @ v[..., None])[..., 0])


def se3_log(X):
    """The body twist·time ξ = (v dt, ω dt) with se3_exp(ξ, 1) = X (4×4, or a
    batch): the constant twist that moves a frame by X in one unit of time.

    ω dt is the θu of R (|θ| < π); v dt = J⁻¹ t, J the matrix of ``se3_exp``'s
    translation, invertible there. ``se3_log(X_prev⁻¹ X_now) / T`` is the twist a
    frame realised over a period T.
    """
    X = np.asarray(X, dtype=float)
    w = theta_u_from_rotation(X[..., :3, :3])
    theta = np.linalg.norm(w, axis=-1)
    _, mcosc, msinc = _angle_functions(theta)
    W = skew(w)
    J = np.eye(3) + mcosc[..., None, None] * W + msinc[..., None, None] * (W @ W)
    v = np.linalg.solve(J, X[..., :3, 3:])[..., 0]
    return np.concatenate([v, w], axis=-1)


def _se3_exp_single(xi):
    """exp of one twist·dt, in scalars: R = cos θ I + sinc W + mcosc w wᵀ and
    t = (sinc I + mcosc W + msinc w wᵀ) v, the same maps as the batched path."""
    vx, vy, vz, x, y, z = xi.tolist()
    theta2 = x * x + y * y + z * z
    sinc, mcosc, msinc = _angle_functions_scalar(math.sqrt(theta2))
    cos = 1.0 - mcosc * theta2
    xy, xz, yz = x * y, x * z, y * z
    w_dot_v = x * vx + y * vy + z * vz
    return np.array([  # Row-major, flat: numpy converts one flat list fastest.
        cos + mcosc * x * x, mcosc * xy - sinc * z, mcosc * xz + sinc * y,
        sinc * vx + mcosc * (y * vz - z * vy) + msinc * x * w_dot_v,
        mcosc * xy + sinc * z, cos + mcosc * y * y, mcosc * yz - sinc * x,
        sinc * vy + mcosc * (z * vx - x * vz) + msinc * y * w_dot_v,
        mcosc * xz - sinc * y, mcosc * yz + sinc * x, cos + mcosc * z * z,
        sinc * vz + mcosc * (x * vy - y * vx) + msinc * z * w_dot_v,
        0.0, 0.0, 0.0, 1.0,
    ]).reshape(4, 4)
