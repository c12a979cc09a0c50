"""Shared scenes of the tests: the target points, camera poses and twists of the
feature tests, the ViSP tutorial's free-camera setting, and the two loops that move
a free camera with drake_vs.spatial's exponential.

Unlike fixtures_reference_math, this builds inputs, not expected values: where the tests built
their poses or moved the camera with drake_vs.spatial (homogeneous,
rotation_from_theta_u, se3_exp, inverse_pose: checked on their own in test_math_spatial),
it still does, so every test sees the same numbers as before."""

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw

from drake_vs.spatial import homogeneous, inverse_pose, rotation_from_theta_u, se3_exp
from fixtures_reference_math import expm_taylor, pose_from_rpy, twist_matrix

# ------------------------------------------------------------ the feature tests

# A square target with two off-plane points, in the object frame O.
P_OP = np.array([
    [-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0],
    [0.03, -0.05, 0.08], [-0.06, 0.02, -0.04],
])
# Camera poses X_CO: tilted, rolled past 90°, upside down.
POSES = [
    pose_from_rpy([0.1, -0.2, 0.3], [0.05, -0.02, 0.8]),
    pose_from_rpy([-0.4, 0.25, 1.2], [-0.1, 0.12, 1.3]),
    pose_from_rpy([2.9, 0.1, -0.5], [0.2, 0.1, 1.0]),
]
# The six unit twists and a random one.
TWISTS = list(np.eye(6)) + [np.random.default_rng(0).normal(size=6)]

# ------------------------------------------- the ViSP free-camera tutorial

# The 20 cm square of diagrams/free_camera_tutorial.yaml, its start pose
# (θu = (10°, −10°, 50°)) and its goal 75 cm in front of it.
SQUARE = np.array([[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]])
X_CO_INITIAL = homogeneous(
    rotation_from_theta_u(np.radians([10.0, -10.0, 50.0])), [0.15, -0.1, 1.0])
X_CdO = homogeneous(np.eye(3), [0.0, 0.0, 0.75])
PERIOD = 0.04
GAIN = 0.5


def rot_z(deg):
    """A turn by deg degrees about the optical axis."""
    return homogeneous(rotation_from_theta_u([0, 0, np.radians(deg)]), [0, 0, 0])


def simulate_free_camera(law, X_CO, steps, period=PERIOD):
    """Free camera: X_WC ← X_WC · exp(v_c Δt) with v_c = law(X_CO), the target fixed
    at the start's X_CO; returns the X_CO and the v_c of each step."""
    X_WO, X_WC, poses, twists = X_CO, np.eye(4), [], []
    for _ in range(steps):
        X_CO = inverse_pose(X_WC) @ X_WO
        v_c = law(X_CO)
        poses.append(X_CO)
        twists.append(v_c)
        X_WC = X_WC @ se3_exp(v_c, period)
    return np.array(poses), np.array(twists)


def fd_jacobian(f, X_CO, h=1e-6):
    """∂f/∂v_c by central differences along the six unit twists, moving the camera
    with se3_exp; the columns on the last axis."""
    cols = []
    for v_c in np.eye(6):
        plus = f(inverse_pose(se3_exp(v_c, h)) @ X_CO)
        minus = f(inverse_pose(se3_exp(v_c, -h)) @ X_CO)
        cols.append((plus - minus) / (2 * h))
    return np.stack(cols, axis=-1)


# -------------------------------------------------- the layer-3 system tests

# Shared by the tests of drake_vs.systems' systems (test_*_system.py): Drake-typed
# poses, outputs evaluated by port name, and the body-twist exponential written out
# with fixtures_reference_math's Taylor series (not drake_vs.spatial's se3_exp).


def body_twist_exp(twist, dt):
    """exp(dt · [twist]) as a 4×4, twist = (v, ω), by fixtures_reference_math's series."""
    return expm_taylor(twist_matrix(np.asarray(twist, float) * dt))


def rigid_transform(rpy, p):
    """RigidTransform(RollPitchYaw(rpy), p)."""
    return RigidTransform(RollPitchYaw(rpy), np.asarray(p, float))


def eval_output(system, context, name):
    """The value of ``system``'s output port ``name`` in ``context``."""
    return system.GetOutputPort(name).Eval(context)
