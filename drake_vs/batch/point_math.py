"""The point scheme's step (IbvsPoints, L̂ the current L_x of 34.12 at the
measured depths) on struct-of-arrays columns: each scalar a (N,) array, each
point coordinate an (n, N) array, so that every operation runs over the batch
instead of over tiny matrices. The same quantities as the layer-2 functions
(``project_points``, ``point_interaction_matrix``, the law 34.5, ``se3_exp``),
to rounding; tests/test_batch_point_path.py holds them to that.

X_CO is kept as a (3, 4, N) array: row i of [R_CO | p_CO] for each run.
"""

import numpy as np

from drake_vs.batch.fast_inverse import cholesky_columns, frobenius_squared, inverse_factor
from drake_vs.spatial import angle_functions

__all__ = ["normal_equations", "pose_columns", "pose_matrices", "project_columns",
           "solve_normal_equations", "step_pose_columns"]


def pose_columns(X_CO):
    """(N, 4, 4) poses → the (3, 4, N) columns."""
    return np.ascontiguousarray(np.moveaxis(X_CO[:, :3, :], 0, -1))


def pose_matrices(X):
    """(3, 4, N) columns → (N, 4, 4) poses."""
    X_CO = np.zeros((X.shape[-1], 4, 4))
    X_CO[:, :3, :] = np.moveaxis(X, -1, 0)
    X_CO[:, 3, 3] = 1.0
    return X_CO


def project_columns(X, p_OP):
    """(x, y, Z) (n, N) each of the target points p_OP (n, 3) seen from X_CO:
    p_CP = R_CO p_OP + p_CO, (x, y) = (X/Z, Y/Z), as ``project_points``; where
    Z ≤ 0, x = y = 0."""
    p_CP = np.matmul(p_OP, X[:, :3, :])  # (3, n, N): one product per coordinate.
    p_CP += X[:, 3, None, :]
    Z = p_CP[2]
    if Z.min() > 0.0:
        inv_Z = 1.0 / Z
        return p_CP[0] * inv_Z, p_CP[1] * inv_Z, Z
    in_front = Z > 0.0
    inv_Z = 1.0 / np.where(in_front, Z, 1.0)
    return (np.where(in_front, p_CP[0] * inv_Z, 0.0),
            np.where(in_front, p_CP[1] * inv_Z, 0.0), Z)


def normal_equations(x, y, inv_Z, ex, ey):
    """(A, b): A = LᵀL as entries ``A[i][j]`` (i ≥ j) and b = Lᵀe (6, N) of the
    stacked L_x (34.12) of the points (x, y) (n, N) at depths 1/inv_Z, e = (ex, ey)
    (n, N): the sums over the points of each row's products, written out (rows
    [−1/Z, 0, x/Z, xy, −(1 + x²), y] and [0, −1/Z, y/Z, 1 + y², −xy, −x])."""
    a = inv_Z
    terms = np.empty((23,) + x.shape)  # Each product written in place, then summed.
    (t_a2, t_a2x, t_a2y, t_axy, t_a1xx, t_ay, t_a1yy, t_ax, t_a2r2, t_ay1r, t_ax1r,
     t_33, t_34, t_x, t_44, t_y, t_r2, t_b0, t_b1, t_b2, t_b3, t_b4, t_b5) = terms
    xx, yy, xy = x * x, y * y, x * y
    one_xx, one_yy = 1.0 + xx, 1.0 + yy
    np.add(xx, yy, out=t_r2)
    np.multiply(a, a, out=t_a2)
    np.multiply(a, x, out=t_ax)
    np.multiply(a, y, out=t_ay)
    np.multiply(t_a2, x, out=t_a2x)
    np.multiply(t_a2, y, out=t_a2y)
    np.multiply(a, xy, out=t_axy)
    np.multiply(a, one_xx, out=t_a1xx)
    np.multiply(a, one_yy, out=t_a1yy)
    np.multiply(t_a2, t_r2, out=t_a2r2)
    one_r2 = 1.0 + t_r2
    np.multiply(t_ay, one_r2, out=t_ay1r)
    np.multiply(t_ax, one_r2, out=t_ax1r)
    xy2 = xy * xy
    np.multiply(one_yy, one_yy, out=t_33)
    t_33 += xy2
    np.multiply(xy, 1.0 + one_r2, out=t_34)
    t_x[...] = x
    np.multiply(one_xx, one_xx, out=t_44)
    t_44 += xy2
    t_y[...] = y
    np.multiply(a, ex, out=t_b0)
    np.multiply(a, ey, out=t_b1)
    np.multiply(t_ax, ex, out=t_b2)
    t_b2 += t_ay * ey
    np.multiply(xy, ex, out=t_b3)
    t_b3 += one_yy * ey
    np.multiply(one_xx, ex, out=t_b4)
    t_b4 += xy * ey
    np.multiply(y, ex, out=t_b5)
    t_b5 -= x * ey
    (s_a2, s_a2x, s_a2y, s_axy, s_a1xx, s_ay, s_a1yy, s_ax, s_a2r2, s_ay1r, s_ax1r,
     s_33, s_34, s_x, s_44, s_y, s_r2, b0, b1, b2, b3, b4, b5) = terms.sum(axis=1)
    zero = np.zeros_like(s_a2)
    A = [[s_a2],
         [zero, s_a2],
         [-s_a2x, -s_a2y, s_a2r2],
         [-s_axy, -s_a1yy, s_ay1r, s_33],
         [s_a1xx, s_axy, -s_ax1r, -s_34, s_44],
         [-s_ay, s_ax, zero, -s_x, -s_y, s_r2]]
    return A, np.array([-b0, -b1, b2, b3, -b4, b5])


def solve_normal_equations(A, b):
    """(A⁻¹ b (6, N), τ = tr(A) ‖C⁻¹‖²_F, ok) by the Cholesky factor A = C Cᵀ:
    τ bounds cond(L)² (fast_inverse.py's proof); ``ok`` False where a pivot is
    not positive (the other outputs then meaningless)."""
    C, inv_d, ok = cholesky_columns(A)
    Y = inverse_factor(C, inv_d)
    n = len(Y)
    z = [sum(Y[i][k] * b[k] for k in range(i + 1)) for i in range(n)]  # C⁻¹ b
    solution = np.array([sum(Y[k][i] * z[k] for k in range(i, n)) for i in range(n)])
    trace = sum(A[i][i] for i in range(n))
    with np.errstate(invalid="ignore", over="ignore"):
        tau = trace * frobenius_squared(Y)
    return solution, tau, ok


def step_pose_columns(X, v, dt):
    """X_CO after the camera moves by exp(dt v̂) (v (6, N) = (v, ω)): X_WC ←
    X_WC exp(dt v̂) with the target fixed gives X_CO ← exp(dt v̂)⁻¹ X_CO =
    [R_Eᵀ | −R_Eᵀ t] X_CO, with R_E = I + sinc W + mcosc W² and
    t = (I + mcosc W + msinc W²) v dt, W = [ω dt]× (Rodrigues, ``se3_exp``),
    written out with W² = w wᵀ − θ² I."""
    u = v[:3] * dt
    w = v[3:] * dt
    t2 = np.sum(w * w, axis=0)
    sinc, mcosc, msinc = angle_functions(np.sqrt(t2))
    w0, w1, w2 = w
    diagonal = 1.0 - mcosc * t2
    sw0, sw1, sw2 = sinc * w0, sinc * w1, sinc * w2
    mw0, mw1, mw2 = mcosc * w0, mcosc * w1, mcosc * w2
    R_E = [[diagonal + mw0 * w0, mw0 * w1 - sw2, mw0 * w2 + sw1],
           [mw1 * w0 + sw2, diagonal + mw1 * w1, mw1 * w2 - sw0],
           [mw2 * w0 - sw1, mw2 * w1 + sw0, diagonal + mw2 * w2]]
    cross = np.array([w1 * u[2] - w2 * u[1], w2 * u[0] - w0 * u[2], w0 * u[1] - w1 * u[0]])
    t = u + mcosc * cross + msinc * (w * np.sum(w * u, axis=0) - t2 * u)
    d = X.copy()
    d[:, 3] -= t
    out = np.empty_like(X)
    for i in range(3):  # Row i of R_Eᵀ d: Σ_k R_E[k][i] d[k].
        np.multiply(R_E[0][i], d[0], out=out[i])
        out[i] += R_E[1][i] * d[1]
        out[i] += R_E[2][i] * d[2]
    return out
