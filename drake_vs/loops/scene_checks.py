"""The checks of a scenario's scene that its field types cannot say: the image
and lens within bounds, the target's points as its scheme needs them, the start
and the goal in view, and the depth past which a run has diverged."""

import numpy as np

from drake_vs.checks import MAX_TRANSLATION, check_integer, check_range
from drake_vs.estimation.homography import estimate_homography
from drake_vs.estimation.status import EstimationStatus
from drake_vs.features.points import project_points
from drake_vs.features.polar import RHO_MIN
from drake_vs.loops.scheme_configs import IbvsPolar, IbvsStereo

__all__ = [
    "FOV_Y_DEG_RANGE",
    "MAX_IMAGE_PIXELS",
    "MAX_TARGET_POINTS",
    "MIN_IMAGE_SIDE",
    "POINT_SEPARATION",
    "check_fov_y_deg",
    "check_image_size",
    "check_points_visible",
    "check_scheme_views",
    "check_target_points",
    "depth_limit",
]

# Each image side ≥ 16 px: the disk detector ignores blobs under 12 px (a disk
# ~4 px across), and four disks apart need ~16 px a side. At most 4096 × 4096
# pixels: a colour + depth frame is then 134 MB and renders in ~1.1 s (measured,
# 2 cores), 35 s of wall time per simulated second at 30 Hz.
MIN_IMAGE_SIDE = 16
MAX_IMAGE_PIXELS = 4096 * 4096
# fov_y [deg]: (0, 180) is what a pinhole can have; [1°, 170°] what a lens has
# (f from 11 to 14 000 px a 240-px height).
FOV_Y_DEG_RANGE = (1.0, 170.0)
# At most 100 target points: each adds 2–4 features, ~4 trace columns and work to
# every step (L is 2n × 6).
MAX_TARGET_POINTS = 100
# Distinct target points are more than this fraction of the target's size apart,
# and points spread beyond a line (a plane) by more than it: closer, two rows of L
# differ by less than that fraction (cond(L) ≳ 10³).
POINT_SEPARATION = 1e-3


def check_points_visible(name, X_CO, p_OP, camera):
    """Raises unless every target point is in front of the camera and in the image."""
    s, Z = project_points(X_CO, p_OP)
    for i, z in enumerate(Z):
        if not z > 0.0:
            raise ValueError(
                f"{name}: target point {i} is behind the camera (Z = {z:.4g} m)")
    inside = camera.contains_normalized(s.reshape(-1, 2))
    for i, ok in enumerate(inside):
        if not ok:
            raise ValueError(
                f"{name}: target point {i} falls outside the "
                f"{camera.width}×{camera.height} image")


def depth_limit(settings, *depths):
    """The depth above which a run counts as ``diverged``."""
    return settings.divergence_depth_ratio * max(float(max(d)) for d in depths)


def check_fov_y_deg(name, fov_y_deg):
    """A vertical field of view [deg] in FOV_Y_DEG_RANGE, as float."""
    return check_range(name, fov_y_deg, at_least=FOV_Y_DEG_RANGE[0],
                       at_most=FOV_Y_DEG_RANGE[1], unit="°")


def check_image_size(name, width, height, *, sides=(".width", ".height")):
    """(width, height) [px] as ints: each ≥ MIN_IMAGE_SIDE, width × height ≤
    MAX_IMAGE_PIXELS. The sides are named ``name`` + ``sides``."""
    width, height = (check_integer(name + side, value, minimum=MIN_IMAGE_SIDE)
                     for side, value in zip(sides, (width, height)))
    if width * height > MAX_IMAGE_PIXELS:
        raise ValueError(f"{name}{sides[0]} × {name}{sides[1]}: {width}×{height} is "
                         f"more than {MAX_IMAGE_PIXELS} pixels (4096×4096: rendering "
                         f"time and memory)")
    return width, height


def check_target_points(name, p_OP, scheme):
    """The target model's points (n, 3) as ``scheme`` needs them: at most
    MAX_TARGET_POINTS and at least the scheme's ``min_points``, within
    MAX_TRANSLATION of O, no two closer than POINT_SEPARATION × the target's size,
    spread beyond a line unless the scheme servoes on the pose alone (a rotation
    about that line changes no image), on a plane, no three of four in a line,
    where the scheme's features are a homography's."""
    n = len(p_OP)
    if n > MAX_TARGET_POINTS:
        raise ValueError(f"{name}: at most {MAX_TARGET_POINTS} points, got {n}")
    if n < scheme.min_points:
        raise ValueError(f"{name}: {scheme.name} needs at least {scheme.min_points} "
                         f"points ({scheme.points_for}), got {n}")
    far = np.linalg.norm(p_OP, axis=1).max()
    if not far <= MAX_TRANSLATION:
        raise ValueError(f"{name}: every point must be within {MAX_TRANSLATION:g} m of "
                         f"the target's origin, got {far:.3g} m")
    if n < 2:
        return
    d = np.linalg.norm(p_OP[:, None] - p_OP[None], axis=-1)
    size = d.max()
    i, j = np.unravel_index(np.argmin(d + np.diag(np.full(n, np.inf))), d.shape)
    if not d[i, j] > POINT_SEPARATION * size:
        raise ValueError(f"{name}: points {min(i, j)} and {max(i, j)} coincide: "
                         f"{d[i, j]:.3g} m apart, not more than {POINT_SEPARATION:g} × "
                         f"the target's size ({size:.3g} m)")
    if getattr(scheme, "spread", True) and not _flatness(p_OP)[1] > POINT_SEPARATION:
        raise ValueError(f"{name}: the points are on a line, and {scheme.name} needs "
                         f"them spread ({scheme.points_for}): a rotation about their "
                         f"line changes no image")
    if getattr(scheme, "planar", False):
        if not _flatness(p_OP)[2] <= POINT_SEPARATION:
            raise ValueError(f"{name}: {scheme.name} needs the points on a plane (a "
                             f"homography maps the images of a plane)")
        for triple in ([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]] if n == 4 else []):
            if not _flatness(p_OP[triple])[1] > POINT_SEPARATION:
                raise ValueError(f"{name}: points {triple} are on a line: a homography "
                                 f"of four points needs no three in a line")


def _flatness(points):
    """The singular values of the centred points over the largest: (1, ≈0, ≈0) on
    a line, (1, s, ≈0) on a plane."""
    sv = np.linalg.svd(points - points.mean(axis=0), compute_uv=False)
    return np.concatenate([sv / sv[0], np.zeros(3 - len(sv))])


def check_scheme_views(scheme, p_OP, X_CdO, X_CO_initial=None):
    """The desired view (and the initial one, if known) of the target points
    ``p_OP`` (X_CO as 4×4) as the scheme's features need them: no point at the
    principal point at the goal for polar features (θ* undefined), every point in
    front of a stereo rig's right camera, a homography from the desired image."""
    views = {"X_CO_desired": X_CdO, "X_CO_initial": X_CO_initial}
    views = {name: X for name, X in views.items() if X is not None}
    s_star, _ = project_points(X_CdO, p_OP)
    rho_star = np.linalg.norm(s_star.reshape(-1, 2), axis=1)
    if isinstance(scheme, IbvsPolar) and np.any(rho_star <= RHO_MIN):
        raise ValueError(f"X_CO_desired: target point {np.argmin(rho_star)} is at the "
                         f"principal point, where its polar angle θ* is undefined")
    if isinstance(scheme, IbvsStereo):
        X_RL = np.linalg.inv(scheme.X_LR.GetDeterministicValue().GetAsMatrix4())
        for view, X_CO in views.items():
            _, Z = project_points(X_RL @ X_CO, p_OP)
            if not np.all(Z > 0.0):
                raise ValueError(f"scheme.X_LR: target point {np.argmin(Z)} is behind "
                                 f"the right camera at {view} (Z = {Z.min():.3g} m)")
    if getattr(scheme, "planar", False):
        for view, X_CO in views.items():
            s, _ = project_points(X_CO, p_OP)
            status = estimate_homography(s.reshape(-1, 2), s_star.reshape(-1, 2)).status
            if status != EstimationStatus.OK:
                raise ValueError(f"{view}: the homography from the desired image to "
                                 f"this one is {status.name.lower()} ({scheme.name})")
