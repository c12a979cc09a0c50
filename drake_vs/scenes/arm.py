"""The Adept Viper 850 arm, the target plate and the floor, added to a MultibodyPlant.

Layer 4. The models live in ``models/`` and are parsed as ``package://drake_vs/...``
(``drake_vs.models.ConfigureParser``).

Kinematics (standard Denavit–Hartenberg; the same table documents
``models/viper850.urdf``). DH step i is

    Rot_z(q_i + θ0_i) · Trans_z(d_i) · Trans_x(a_i) · Rot_x(α_i)

and 0T6(q) is the product of the six steps. The joint coordinates are those of ViSP's
``vpViper850`` (same zero and signs; 0T6 is ViSP's ``get_fMe``), so the robot's joint
limits apply as they are. There are no fixed transforms to remember: the frame of
``base_link`` is DH frame 0 and the frame of ``link6`` is DH frame 6 (the flange), so
``plant.CalcRelativeTransform(ctx, base_link, link6)`` is 0T6(q).

* q = 0: upper arm horizontal along +x of the base, forearm vertical (elbow bent
  90°), flange pointing up, wrist centre at (0.35, 0, 0.74) m.
* ``VIPER850_Q_READY`` = (0, −90°, 180°, 0, 90°, 0): upper arm up, forearm forward,
  flange (and the camera) looking straight down.

Camera mount: the URDF frame ``viper850::camera_optical`` on ``link6`` at
``X_6C = Trans_z(0.05)`` (``VIPER850_X_6C``): +Z_C along the flange's outward axis z6,
X_C = x6, Y_C = y6.

Target plate: its frame O has the front face as the plane z = 0 and +Z_O toward the
viewer; the disks (red, green, blue, yellow) are centred on ``TARGET_POINTS_O``. A
camera looking at the front has Z_C opposite Z_O, e.g.
``X_CO = RigidTransform(RollPitchYaw(π, 0, 0), [0, 0, Z])``.
"""

import math

import numpy as np

from drake_vs.models import AddWeldedModel

VIPER850_URL = "package://drake_vs/viper850.urdf"
TARGET_PLATE_URL = "package://drake_vs/target_plate.sdf"
FLOOR_URL = "package://drake_vs/floor.sdf"

# (d_i [m], a_i [m], α_i [rad], θ0_i [rad]) for joints 1..6; θ_i = q_i + θ0_i.
VIPER850_DH = (
    (0.335, 0.075, -math.pi / 2, 0.0),
    (0.0, 0.365, 0.0, 0.0),
    (0.0, 0.090, -math.pi / 2, math.pi),
    (0.405, 0.0, math.pi / 2, 0.0),
    (0.0, 0.0, -math.pi / 2, 0.0),
    (0.080, 0.0, 0.0, math.pi),
)

# Joint position limits [rad] (the Viper 850's software limits, as in the URDF).
VIPER850_POSITION_LOWER = tuple(math.radians(x) for x in (-170, -190, -29, -190, -120, -360))
VIPER850_POSITION_UPPER = tuple(math.radians(x) for x in (170, 45, 256, 190, 120, 360))

# Upper arm up, forearm forward, flange pointing down (−z of the base).
VIPER850_Q_READY = (0.0, -math.pi / 2, math.pi, 0.0, math.pi / 2, 0.0)

# Pose of the camera_optical frame C in link6 (= DH frame 6).
VIPER850_X_6C = np.array([[1.0, 0.0, 0.0, 0.0],
                          [0.0, 1.0, 0.0, 0.0],
                          [0.0, 0.0, 1.0, 0.05],
                          [0.0, 0.0, 0.0, 1.0]])

# The target's four points in O, in order; the disk colours, in the same order.
TARGET_POINTS_O = np.array([[-0.1, -0.1, 0.0],
                            [0.1, -0.1, 0.0],
                            [0.1, 0.1, 0.0],
                            [-0.1, 0.1, 0.0]])
TARGET_DISK_COLORS = ("red", "green", "blue", "yellow")
TARGET_DISK_RADIUS = 0.02


def dh_transform(d, a, alpha, theta):
    """Returns the 4×4 standard-DH step Rot_z(θ) Trans_z(d) Trans_x(a) Rot_x(α).

    Args:
        d: offset along the previous z axis [m].
        a: length of the common normal, along the new x axis [m].
        alpha: twist about the new x axis [rad].
        theta: rotation about the previous z axis [rad].

    Returns:
        The (4, 4) homogeneous matrix of frame i in frame i−1.
    """
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct],
                     [st, ct * ca, -ct * sa, a * st],
                     [0.0, sa, ca, d],
                     [0.0, 0.0, 0.0, 1.0]])


def viper850_forward_kinematics(q):
    """Forward kinematics of the Viper 850 from ``VIPER850_DH`` (plain numpy).

    Args:
        q: the six joint angles [rad].

    Returns:
        The (4, 4) pose 0T6 of DH frame 6 (the flange, = the ``link6`` frame) in DH
        frame 0 (= the ``base_link`` frame).

    Raises:
        ValueError: if ``q`` does not hold six numbers.
    """
    q = np.asarray(q, dtype=float).reshape(-1)
    if q.shape != (6,):
        raise ValueError(f"viper850_forward_kinematics: q needs 6 values, got {q.size}")
    T = np.eye(4)
    for q_i, (d, a, alpha, theta0) in zip(q, VIPER850_DH):
        T = T @ dh_transform(d, a, alpha, q_i + theta0)
    return T


def AddViper850(plant, parser=None, *, X_WB=None):
    """Adds the Viper 850 arm (``viper850``) and welds its ``base_link`` to the world.

    Call before ``plant.Finalize()``. The arm has revolute joints ``joint1`` …
    ``joint6``, actuators ``joint1_motor`` … ``joint6_motor``, the flange body
    ``link6`` and the camera mount frame ``camera_optical``.

    Args:
        plant: a MultibodyPlant (registered with a SceneGraph for geometry).
        parser: a Parser for ``plant``; by default a new one. ``package://drake_vs``
            is registered on it if it is not already.
        X_WB: pose of ``base_link`` in the world (default: identity).

    Returns:
        The ModelInstanceIndex of the arm.
    """
    return AddWeldedModel(plant, parser, VIPER850_URL, "base_link", X_WB)


def AddTarget(plant, parser=None, *, X_WO):
    """Adds the target plate (``target_plate``) welded to the world with frame O at X_WO.

    Args:
        plant: a MultibodyPlant (registered with a SceneGraph for geometry).
        parser: a Parser for ``plant``; by default a new one.
        X_WO: pose of the plate's frame O (front face z = 0, +Z_O toward the viewer)
            in the world.

    Returns:
        The ModelInstanceIndex of the plate.
    """
    return AddWeldedModel(plant, parser, TARGET_PLATE_URL, "plate", X_WO)


def AddFloor(plant, parser=None, *, X_WF=None):
    """Adds the floor (``floor``), a 4 × 4 m slab whose top face is z = 0 of its frame.

    Args:
        plant: a MultibodyPlant (registered with a SceneGraph for geometry).
        parser: a Parser for ``plant``; by default a new one.
        X_WF: pose of the floor's frame in the world (default: identity, the top face
            is the world's z = 0 plane).

    Returns:
        The ModelInstanceIndex of the floor.
    """
    return AddWeldedModel(plant, parser, FLOOR_URL, "floor", X_WF)
