"""The image of a circle: ellipse features and their interaction matrix (34.2.7).

A circle (a disk's rim) of radius R, centre c and unit normal n in the camera
frame C lies in the plane nᵀP = d, d = nᵀc, whose points at image point m = (x, y, 1)
have 1/Z = nᵀm / d = A x + B y + C. A ray P = Z m meets the circle where
|d m − (nᵀm) c|² = R² (nᵀm)²: the cone's image is the conic mᵀ Q m = 0 with

    Q = (d I − c nᵀ)ᵀ (d I − c nᵀ) − R² n nᵀ,

negative inside the ellipse. The features, named as ViSP's vpFeatureEllipse names
its, are s = (x_g, y_g, n20, n11, n02): the centre of the ellipse (its centroid as a region)
and its normalised centred moments n_ij = μ_ij / a (a the area), i.e. the region's
covariance; for the ellipse (p − x_g)ᵀ M⁻¹ (p − x_g) ≤ 1 that is M / 4.

L (5×6) is ``drake_vs.features.ellipse_interaction``'s.

The projection of the circle's centre is not the ellipse's centre (the near half
covers more image); it is the pole, with respect to the conic, of the plane's
vanishing line nᵀm = 0 (projection keeps pole and polar, and the centre is the
pole of the line at infinity): m_c ∝ Q⁻¹ n, which ``circle_centre_projection``
returns from s and the plane's normal (or (A, B, C), parallel to it).
"""

import math

import cv2
import numpy as np

from drake_vs.checks import check_positive, check_shape
from drake_vs.features.ellipse_interaction import ellipse_interaction_matrix
from drake_vs.features.feature_set import FeatureSet, check_invalid_policy, mark_lost
from drake_vs.features.points import desired_points, measured_points, points_from_image

ELLIPSE_FEATURE_NAMES = ("x_g", "y_g", "n20", "n11", "n02")
# |d| / ‖c‖ below this: the camera centre lies in the circle's plane (edge-on).
_EDGE_ON_TOL = 1e-6

__all__ = [
    "ELLIPSE_FEATURE_NAMES",
    "circle_centre_projection",
    "circle_image_conic",
    "circle_plane",
    "conic_from_ellipse",
    "ellipse_features",
    "ellipse_features_from_conic",
    "ellipse_features_from_contour",
    "ellipse_features_from_mask",
    "ellipse_features_from_pixel_moments",
    "ellipse_features_from_points",
    "ellipse_interaction_matrix",
]


def _circle_in_camera(X_CO, radius, p_OS, n_O):
    """The circle's centre c and unit normal n in C, and its radius, checked."""
    X_CO = check_shape("X_CO", X_CO, (4, 4))
    radius = check_positive("radius", radius)
    p_OS = check_shape("p_OS", p_OS, (3,))
    n_O = check_shape("n_O", n_O, (3,))
    norm = np.linalg.norm(n_O)
    if not norm > 0.0:
        raise ValueError("n_O: the circle's normal must be a non-zero vector")
    c = X_CO[:3, :3] @ p_OS + X_CO[:3, 3]
    n = X_CO[:3, :3] @ (n_O / norm)
    # The circle's nearest point to the plane Z = 0 is R sin(tilt) below c_z.
    z_min = c[2] - radius * math.sqrt(max(1.0 - n[2] * n[2], 0.0))
    if not z_min > 0.0:
        raise ValueError(f"X_CO: the circle is not wholly in front of the camera "
                         f"(its nearest point has Z = {z_min:.3g} m)")
    if abs(n @ c) <= _EDGE_ON_TOL * np.linalg.norm(c):
        raise ValueError("X_CO: the circle is seen edge-on (the camera lies in its "
                         "plane), its image is a segment, not an ellipse")
    return c, n, radius


def circle_plane(X_CO, p_OS=(0.0, 0.0, 0.0), n_O=(0.0, 0.0, 1.0)):
    """(A, B, C) of the plane through p_OS with normal n_O (in O): 1/Z = A x + B y + C
    for the points of that plane seen at image point (x, y)."""
    X_CO = check_shape("X_CO", X_CO, (4, 4))
    n = X_CO[:3, :3] @ check_shape("n_O", n_O, (3,))
    c = X_CO[:3, :3] @ check_shape("p_OS", p_OS, (3,)) + X_CO[:3, 3]
    d = n @ c
    if not abs(d) > _EDGE_ON_TOL * np.linalg.norm(n) * np.linalg.norm(c):
        raise ValueError("X_CO: the plane is seen edge-on (the camera lies in it), "
                         "1/Z = A x + B y + C is not defined")
    return n / d


def circle_image_conic(X_CO, radius, p_OS=(0.0, 0.0, 0.0), n_O=(0.0, 0.0, 1.0)):
    """Q (3×3, symmetric) of the image of the circle of ``radius`` centred at p_OS
    with normal n_O (both in O), O at pose X_CO: mᵀ Q m < 0 inside the ellipse.

    Raises:
        ValueError: a bad argument, a circle partly behind the camera (its image is
        no ellipse) or seen edge-on.
    """
    c, n, radius = _circle_in_camera(X_CO, radius, p_OS, n_O)
    M = (n @ c) * np.eye(3) - np.outer(c, n)
    return M.T @ M - radius * radius * np.outer(n, n)


def ellipse_features_from_conic(Q):
    """s = (x_g, y_g, n20, n11, n02) of the ellipse mᵀ Q m = 0 (either sign of Q).

    With Q = [[Q2, q], [qᵀ, q0]] the centre is x_g = −Q2⁻¹ q and the ellipse is
    (p − x_g)ᵀ Q2 (p − x_g) = k, k = qᵀ Q2⁻¹ q − q0, so M = k Q2⁻¹ and n = M / 4.
    """
    Q = check_shape("Q", Q, (3, 3))
    Q = 0.5 * (Q + Q.T)
    if np.trace(Q[:2, :2]) < 0.0:
        Q = -Q
    Q2, q = Q[:2, :2], Q[:2, 2]
    if not np.linalg.det(Q2) > 1e-12 * np.trace(Q2) ** 2:
        raise ValueError("Q: the conic is not an ellipse (its quadratic part is not "
                         "definite)")
    centre = -np.linalg.solve(Q2, q)
    k = -(q @ centre) - Q[2, 2]  # qᵀ Q2⁻¹ q − q0
    if not k > 0.0:
        raise ValueError("Q: the conic is not a real ellipse (empty or a point)")
    n = 0.25 * k * np.linalg.inv(Q2)
    return np.array([centre[0], centre[1], n[0, 0], 0.5 * (n[0, 1] + n[1, 0]), n[1, 1]])


def conic_from_ellipse(s):
    """The conic Q of the ellipse with features s, scaled so that mᵀ Q m = −1 at
    its centre (the inverse of ``ellipse_features_from_conic``)."""
    s = check_shape("s", s, (5,))
    x_g = s[:2]
    N = np.array([[s[2], s[3]], [s[3], s[4]]])
    if not (s[2] > 0.0 and np.linalg.det(N) > 0.0):
        raise ValueError(f"s: n20, n11, n02 = {s[2:].tolist()} are not the moments "
                         f"of an ellipse (need n20 > 0, n20 n02 > n11²)")
    Q2 = 0.25 * np.linalg.inv(N)  # M⁻¹, M = 4 N
    Q = np.empty((3, 3))
    Q[:2, :2] = Q2
    Q[:2, 2] = Q[2, :2] = -Q2 @ x_g
    Q[2, 2] = x_g @ Q2 @ x_g - 1.0
    return Q


def ellipse_features(X_CO, radius, p_OS=(0.0, 0.0, 0.0), n_O=(0.0, 0.0, 1.0)):
    """(s, plane): the features s (5,) of the circle's image, in closed form, and the
    (A, B, C) (3,) of its plane, which ``ellipse_interaction_matrix`` takes.

    Raises:
        ValueError: as ``circle_image_conic``.
    """
    Q = circle_image_conic(X_CO, radius, p_OS, n_O)
    return ellipse_features_from_conic(Q), circle_plane(X_CO, p_OS, n_O)


def ellipse_features_from_contour(xy):
    """s of the conic fitted (algebraic least squares) to N ≥ 5 image points (N, 2)
    on the ellipse's contour, in normalised coordinates.

    The points are centred and scaled first (Hartley), so that the fit keeps its
    digits for a small ellipse far from the image centre.
    """
    xy = check_shape("xy", xy, (None, 2))
    if len(xy) < 5:
        raise ValueError(f"xy: a conic needs at least 5 points, got {len(xy)}")
    mean = xy.mean(axis=0)
    scale = math.sqrt(2.0) / max(np.sqrt(np.mean(np.sum((xy - mean) ** 2, axis=1))),
                                 1e-300)
    p = (xy - mean) * scale
    x, y = p[:, 0], p[:, 1]
    D = np.column_stack([x * x, x * y, y * y, x, y, np.ones_like(x)])
    a, b, c, d, e, f = np.linalg.svd(D, full_matrices=False)[2][-1]
    Q_scaled = np.array([[a, b / 2, d / 2], [b / 2, c, e / 2], [d / 2, e / 2, f]])
    T = np.array([[scale, 0.0, -scale * mean[0]], [0.0, scale, -scale * mean[1]],
                  [0.0, 0.0, 1.0]])  # m_scaled = T m
    return ellipse_features_from_conic(T.T @ Q_scaled @ T)


def ellipse_features_from_pixel_moments(uv, second_moments, camera):
    """s of a region from its centroid uv (2,) and its centred second moments
    (μ20, μ11, μ02) / area (3,) in pixels, through the ``PinholeCamera`` (34.7):
    x = (u − c_u)/f_x scales μ20 by 1/f_x², μ11 by 1/(f_x f_y), μ02 by 1/f_y²."""
    uv = check_shape("uv", uv, (2,))
    mu = check_shape("second_moments", second_moments, (3,))
    x_g = camera.pixel_to_normalized(uv)
    fx, fy = camera.focal_x, camera.focal_y
    return np.array([x_g[0], x_g[1], mu[0] / (fx * fx), mu[1] / (fx * fy),
                     mu[2] / (fy * fy)])


def ellipse_features_from_mask(mask, camera, pixel_offset=0.0):
    """s of a region from its image moments: a binary (or weighted) mask (H, W) whose
    pixel (row i, column j) is at (u, v) = (j, i) + ``pixel_offset``, and the
    ``PinholeCamera`` that maps pixels to normalised coordinates (34.7)."""
    mask = np.asarray(mask)
    if mask.ndim != 2:
        raise ValueError(f"mask: expected an (H, W) image, got shape {mask.shape}")
    m = cv2.moments(np.ascontiguousarray(mask, dtype=np.float32), binaryImage=False)
    if not m["m00"] > 0.0:
        raise ValueError("mask: the region is empty")
    uv = np.array([m["m10"], m["m01"]]) / m["m00"] + pixel_offset
    mu = np.array([m["mu20"], m["mu11"], m["mu02"]]) / m["m00"]
    return ellipse_features_from_pixel_moments(uv, mu, camera)


def circle_centre_projection(s, normal_C):
    """(x, y) where the circle's centre projects, from its ellipse's features s and
    its plane's normal in C (any scale, or the plane's (A, B, C)): the pole
    Q⁻¹ n of the plane's vanishing line nᵀm = 0.

    The ellipse's centre (x_g, y_g) is the centroid of the image region, which a
    moment-based detector measures; this removes its perspective bias.
    """
    Q = conic_from_ellipse(s)
    n = check_shape("normal_C", normal_C, (3,))
    if not np.linalg.norm(n) > 0.0:
        raise ValueError("normal_C: must be a non-zero vector")
    m = np.linalg.solve(Q, n)
    if not abs(m[2]) > 1e-12 * np.linalg.norm(m):
        raise ValueError("normal_C: the plane is seen edge-on, its centre has no image")
    return m[:2] / m[2]


def _ellipse_of_points(s, Z):
    """(s_e, L) of the ellipse through image points s (2N,) at depths Z (N,) on a
    circle's rim, its plane fitted to the points (xZ, yZ, Z); ValueError if the
    points are on no ellipse or their plane passes through the camera."""
    P = points_from_image(s, Z)
    centre = P.mean(axis=0)
    normal = np.linalg.svd(P - centre)[2][-1]
    d = normal @ centre
    if not abs(d) > _EDGE_ON_TOL * np.linalg.norm(centre):
        raise ValueError("the points' plane passes through the camera (edge-on)")
    s_e = ellipse_features_from_contour(s.reshape(-1, 2))
    return s_e, ellipse_interaction_matrix(s_e, normal / d)


def ellipse_features_from_points(s, Z, s_star=None, Z_star=None, *, invalid="raise"):
    """FeatureSet of the ellipse (x_g, y_g, n20, n11, n02) through measured points
    on a circle's rim: s (2N,) normalised image points, N ≥ 5, Z (N,) their depths
    (for the plane (A, B, C) that L needs); s*, Z* the same at the goal (None: s*
    = s). Five features: they fix the circle's centre and normal, not the
    rotation about that normal. A view with a point not measured, or points on no
    ellipse, "raise"s a ValueError or ("nan") gives s NaN and L 0."""
    check_invalid_policy(invalid)
    s, Z, seen = measured_points(s, Z)
    if s.ndim != 1 or s.size < 10:
        raise ValueError(f"ellipse features: need N ≥ 5 points (2N,), got {s.shape}")
    ok = bool(np.all(seen))
    f, L = np.zeros(5), np.zeros((5, 6))
    if ok:
        try:
            f, L = _ellipse_of_points(s, Z)
        except ValueError:
            ok = False
    f_star = f
    if s_star is not None or Z_star is not None:
        s_star, Z_star = desired_points(
            s_star, Z_star, Z.size, "ellipse features: a point is behind the desired "
            "camera")
        try:
            f_star = _ellipse_of_points(s_star, Z_star)[0]
        except ValueError:
            raise ValueError("ellipse features: the desired view's points are on no "
                             "ellipse (target_points must lie on a circle's rim)"
                             ) from None
    return mark_lost(FeatureSet(s=f, s_star=f_star, L=L), ok, invalid,
                     "ellipse features: a point is not measured or the points are "
                     "on no ellipse")
