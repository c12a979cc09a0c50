"""Eye-to-hand joint-space visual servoing (34.9, Fig. 34.15b), layer 2 (numpy).

A camera C fixed in the robot's workspace watches features on the tool (here a
marker plate M on the flange N). The features move with the tool; the feature
Jacobian J_s (ṡ = J_s q̇ for a static camera) is

* −L_s ᶜX_N ᴺJ(q) (34.36), with ᴺJ(q) the tool's Jacobian expressed in N and
  ᶜX_N the twist transform from N to C, which changes as the robot moves (it is
  X_CN = X_C0 X_0N(q), from the kinematics or a pose estimate);
* −L_s ᶜX_0 ⁰J(q) (34.37), with ⁰J(q) the tool's Jacobian referenced at the base
  frame 0 (``base_referenced_jacobian``) and the constant extrinsic ᶜX_0, for
  which a coarse estimate usually suffices.

The minus sign: a point fixed on the tool, moved by a tool twist V (expressed
in C, at C's origin), has ṗ_C = v + ω × p_C; a camera moving by the same twist
past a static point sees ṗ_C = −v − ω × p_C, which is what L_s describes
(34.12). So the same robot motion moves the image in opposite directions in an
eye-in-hand and an eye-to-hand system (Fig. 34.15, bottom).

Twists are the library's (v, ω), linear part first (``drake_vs.spatial``).
"""

import typing

import numpy as np

from drake_vs.control.law import DEFAULT_RCOND, pseudo_inverse
from drake_vs.spatial import twist_transform

__all__ = [
    "JointSpaceMargins",
    "base_referenced_jacobian",
    "eye_to_hand_feature_jacobian",
    "eye_to_hand_feature_jacobian_from_base",
    "joint_space_stability_margins",
]


def base_referenced_jacobian(X_0N, J_N):
    """⁰J = ⁰X_N ᴺJ: the tool's Jacobian referenced at, and expressed in, frame 0
    (the Jacobian ⁰J(q) of 34.37; ⁰X_N the twist transform (34.15)).

    ⁰J q̇ is the tool's twist (v, ω) expressed in 0 *at 0's origin*: ω is the
    tool's angular velocity and v the velocity of the point of the tool that is
    at 0's origin (v_No + ω × (0 − p_0N)). This is the convention (34.37) needs,
    since ᶜX_0 then moves it, as a twist, to C's origin.

    It is NOT the velocity of N's origin expressed in 0 (blockdiag(R_0N, R_0N) ᴺJ,
    Drake's J_V_W_N expressed in W): that is the other common convention and it
    gives a wrong J_s in (34.37), off by ω × p_0N in the linear rows.

    Args:
        X_0N: (..., 4, 4) pose of the tool frame N in the base frame 0 (forward
            kinematics).
        J_N: (..., 6, n) the tool's body Jacobian ᴺJ: the twist of N, expressed in
            N at N's origin, (v, ω) rows (Drake's J_V_WN_N, measured in the world,
            with its halves swapped by ``spatial.reorder_twist(J, axis=-2)``).

    Returns:
        (..., 6, n) ⁰J.
    """
    X_0N = np.asarray(X_0N, dtype=float)
    V_0N = twist_transform(X_0N[..., :3, :3], X_0N[..., :3, 3])
    return V_0N @ np.asarray(J_N, dtype=float)


def eye_to_hand_feature_jacobian(L_s, X_CN, J_N):
    """J_s = −L_s ᶜX_N ᴺJ(q) (34.36): the feature Jacobian of features on the tool
    seen by a fixed camera.

    Args:
        L_s: (..., k, 6) interaction matrix of the features at their current
            value (columns in (v, ω) order), e.g. ``point_interaction_matrix``.
        X_CN: (..., 4, 4) current pose of the tool frame N in the camera frame C
            (X_C0 X_0N(q)); it changes as the robot moves.
        J_N: (..., 6, n) the tool's body Jacobian ᴺJ in (v, ω) order, expressed in N
            (see ``base_referenced_jacobian``).

    Returns:
        (..., k, n) J_s, so that ṡ = J_s q̇ for a static camera.
    """
    X_CN = np.asarray(X_CN, dtype=float)
    V_CN = twist_transform(X_CN[..., :3, :3], X_CN[..., :3, 3])
    return -(np.asarray(L_s, dtype=float) @ V_CN @ np.asarray(J_N, dtype=float))


def eye_to_hand_feature_jacobian_from_base(L_s, X_C0, J_0):
    """J_s = −L_s ᶜX_0 ⁰J(q) (34.37): the same J_s as (34.36), through the
    constant camera extrinsic ᶜX_0.

    With the true X_C0 and ⁰J = ``base_referenced_jacobian(X_0N, J_N)`` it equals
    ``eye_to_hand_feature_jacobian(L_s, X_C0 X_0N, J_N)`` exactly (ᶜX_0 ⁰X_N =
    ᶜX_N). With an estimate of X_C0 (a coarse calibration, e.g.
    ``drake_vs.estimation.hand_eye.calibrate_eye_to_hand``) it is the Ĵ_s of the
    law (34.38); ``joint_space_stability_margins`` says what the error costs.

    Args:
        L_s: (..., k, 6) interaction matrix ((v, ω) columns).
        X_C0: (..., 4, 4) pose of the base frame 0 in the camera frame C.
        J_0: (..., 6, n) ⁰J, referenced at 0's origin and expressed in 0.

    Returns:
        (..., k, n) J_s.
    """
    X_C0 = np.asarray(X_C0, dtype=float)
    V_C0 = twist_transform(X_C0[..., :3, :3], X_C0[..., :3, 3])
    return -(np.asarray(L_s, dtype=float) @ V_C0 @ np.asarray(J_0, dtype=float))


class JointSpaceMargins(typing.NamedTuple):
    """The result of ``joint_space_stability_margins``.

    Attributes:
        symmetric: λ_min of the symmetric part of Ĵ_s⁺ J_s (n×n): positive for
            the sufficient condition Ĵ_s⁺ J_s > 0 (34.40).
        eigenvalue: the smallest real part of the eigenvalues of Ĵ_s⁺ J_s:
            positive for local asymptotic stability (near the goal, Ĵ_s⁺ e
            evolves as d/dt (Ĵ_s⁺ e) = −λ Ĵ_s⁺ J_s (Ĵ_s⁺ e), as in 34.1).
            Always ≥ ``symmetric``.
    """

    symmetric: np.ndarray
    eigenvalue: np.ndarray


def joint_space_stability_margins(J_s_hat, J_s, rcond=DEFAULT_RCOND):
    """The positivity tests of the joint-space law (34.38), when the true J_s is
    known.

    M = Ĵ_s⁺ J_s (n×n), Ĵ_s⁺ the library's pseudo-inverse (``law.pseudo_inverse``,
    singular values below rcond·σ_max dropped). Returned:

    * ``symmetric`` = λ_min((M + Mᵀ)/2): M > 0 (xᵀ M x > 0 for x ≠ 0) when it is
      positive. The chapter's sufficient condition for k > n is Ĵ_s⁺ J_s > 0
      (34.40, local). For k = n it states J_s Ĵ_s⁺ > 0 (34.39, global); for an
      invertible Ĵ_s that matrix is similar to M (same eigenvalues) but its
      symmetric part differs, so ``symmetric`` is the (34.40) form in both cases.
    * ``eigenvalue`` = min Re λ(M): what local stability needs. For any
      eigenvector x, Re λ = Re(x* M x)/x* x ≥ ``symmetric``, so this margin is the
      larger (less conservative) one.

    Ĵ_s = J_s of full column rank gives M = I: both margins 1.

    Args:
        J_s_hat: (..., k, n) the Ĵ_s the law uses.
        J_s: (..., k, n) the true J_s.
        rcond: see ``law.pseudo_inverse``.

    Returns:
        JointSpaceMargins(symmetric, eigenvalue): floats for one pair, (...,)
        arrays for a batch. Where an input has a non-finite entry both are NaN
        (LAPACK is never handed a NaN or inf), so a test ``margin > 0`` fails.
    """
    J_s_hat = np.asarray(J_s_hat, dtype=float)
    J_s = np.asarray(J_s, dtype=float)
    if J_s_hat.shape[-2:] != J_s.shape[-2:]:
        raise ValueError(f"joint_space_stability_margins: J_s_hat has shape "
                         f"{J_s_hat.shape}, J_s {J_s.shape}; their last two axes "
                         f"(k, n) must agree")
    if J_s_hat.ndim == 2 and J_s.ndim == 2:  # One sample: no batch overhead.
        if not (np.isfinite(J_s_hat).all() and np.isfinite(J_s).all()):
            return JointSpaceMargins(float("nan"), float("nan"))
        M = pseudo_inverse(J_s_hat, rcond)[0] @ J_s
        symmetric = float(np.linalg.eigvalsh(0.5 * (M + M.T))[0])
        return JointSpaceMargins(symmetric, float(np.linalg.eigvals(M).real.min()))
    J_s_hat, J_s = np.broadcast_arrays(J_s_hat, J_s)
    finite = np.isfinite(J_s_hat).all(axis=(-2, -1)) & np.isfinite(J_s).all(
        axis=(-2, -1))
    J_s_hat = np.where(finite[..., None, None], J_s_hat, 0.0)
    J_s = np.where(finite[..., None, None], J_s, 0.0)
    M = pseudo_inverse(J_s_hat, rcond)[0] @ J_s
    symmetric = np.linalg.eigvalsh(0.5 * (M + np.swapaxes(M, -1, -2)))[..., 0]
    eigenvalue = np.linalg.eigvals(M).real.min(axis=-1)
    return JointSpaceMargins(np.where(finite, symmetric, np.nan),
                             np.where(finite, eigenvalue, np.nan))
