"""Independent references for the tests: written out plainly, sharing no code with
the library they check (numpy and pydrake only)."""

import numpy as np
from pydrake.math import RollPitchYaw, RotationMatrix

# The step of the central differences along a twist.
H = 1e-6


def twist_matrix(v_c):
    """The 4×4 matrix [[ [ω]×, v ], [0, 0]] of a body twist v_c = (v, ω)."""
    v, w = np.asarray(v_c[:3], float), np.asarray(v_c[3:], float)
    M = np.zeros((4, 4))
    M[:3, :3] = [[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]]
    M[:3, 3] = v
    return M


def expm_taylor(M, terms=30):
    """Truncated Taylor series of the matrix exponential (fine for ‖M‖ ≲ 3)."""
    out = np.eye(M.shape[0])
    term = np.eye(M.shape[0])
    for k in range(1, terms):
        term = term @ M / k
        out = out + term
    return out


def pose_from_rpy(rpy, p):
    """The 4×4 pose with Drake's roll-pitch-yaw rotation and translation p."""
    X = np.eye(4)
    X[:3, :3] = RotationMatrix(RollPitchYaw(rpy)).matrix()
    X[:3, 3] = p
    return X


def moved(X_CO, v_c, dt):
    """X_CO after the camera moves with body twist v_c for dt (exact exponential)."""
    return expm_taylor(twist_matrix(v_c) * -dt) @ X_CO


def twist_derivative(f, X_CO, v_c, h=H, difference=np.subtract):
    """d/dt f(X_CO(t)) at t = 0 as the camera moves with body twist v_c, by central
    differences: difference(f(X(h)), f(X(−h))) / 2h, with X(t) = moved(X_CO, v_c, t)
    (`difference` wraps angles where f has some)."""
    return difference(f(moved(X_CO, v_c, h)), f(moved(X_CO, v_c, -h))) / (2 * h)


def L_points(s, Z):
    """The 2N×6 interaction matrix of the image points s = (x₁, y₁, …) at depths Z:
    the chapter's (34.12), one point at a time."""
    rows = []
    for (x, y), z in zip(np.asarray(s, float).reshape(-1, 2), np.asarray(Z, float).ravel()):
        rows.append([-1 / z, 0, x / z, x * y, -(1 + x * x), y])
        rows.append([0, -1 / z, y / z, 1 + y * y, -x * y, -x])
    return np.array(rows)


def theta_u(R):
    """θu of a 3×3 rotation, from Drake's AngleAxis."""
    aa = RotationMatrix(np.asarray(R)).ToAngleAxis()
    return aa.angle() * aa.axis()
