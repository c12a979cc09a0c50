"""Rendered fiducial corners against the projected corners (issue 15).

Renders an AprilTag 36h11 (0.1 m) at 24 fixed poses (0.3–0.8 m away, tilted up
to 30° out of plane, any roll; ``sample_marker_poses``) with RenderEngineVtk,
detects it with drake_vs.vision.fiducials and prints the corner error against
the exact projection of ``marker_corners_O``: median, 95th percentile and max
of |error| in px, the mean error vector (the half-pixel convention check) and
the mean inward error (a square found too small), at 320×240 and 640×480, with
OpenCV's sub-pixel corners alone and after ``refine_marker_edges``, the
detection time per frame (noisy: the machine is shared), and the error of the
IPPE_SQUARE pose from the refined corners (translation mm, rotation °).

    .venv/bin/python benchmarks/bench_fiducials.py
"""

import time

import numpy as np

from drake_vs.camera_model import RENDERED_PIXEL_OFFSET
from drake_vs.estimation.square_pnp import (
    choose_square_marker_pose, estimate_square_marker_poses)
from drake_vs.features.points import project_points
from drake_vs.scenes.fiducial_target import (
    FiducialCameraScene, inward_errors, sample_marker_poses)
from drake_vs.spatial import theta_u_from_rotation
from drake_vs.vision.fiducials import detect_markers

MARKER_ID = 7


def corner_errors(image_size, poses, *, refine_edges=True):
    """The rendered marker's corners against their projection at ``poses``:
    (errors (n, 4, 2) px, projected corners (n, 4, 2) px, detection times s,
    frames where the marker was lost, the PinholeCamera)."""
    scene = FiducialCameraScene(image_size=image_size, marker_id=MARKER_ID)
    errors, projected, times, lost = [], [], [], 0
    for X_CO in poses:
        image = scene.render(X_CO)
        start = time.perf_counter()
        detections = detect_markers(image, "apriltag_36h11", [MARKER_ID],
                                    refine_edges=refine_edges)
        times.append(time.perf_counter() - start)
        if not detections.all_found:
            lost += 1
            continue
        s, _ = project_points(X_CO.GetAsMatrix4(), scene.corners_O)
        uv_true = scene.camera.normalized_to_pixel(s.reshape(-1, 2))
        errors.append(detections.corners[0] + RENDERED_PIXEL_OFFSET - uv_true)
        projected.append(uv_true)
    return np.array(errors), np.array(projected), np.array(times), lost, scene.camera


def pose_errors(camera, poses, errors, projected):
    """(translation errors mm, rotation errors °) of the chosen IPPE_SQUARE pose
    from the detected corners (projected + errors), every marker found."""
    translation_mm, rotation_deg = [], []
    for X_CO, detected in zip(poses, projected + errors):
        result = estimate_square_marker_poses(camera.pixel_to_normalized(detected), 0.1)
        X_est, X_true = choose_square_marker_pose(result).X_CO, X_CO.GetAsMatrix4()
        translation_mm.append(1e3 * np.linalg.norm(X_est[:3, 3] - X_true[:3, 3]))
        rotation_deg.append(np.degrees(np.linalg.norm(
            theta_u_from_rotation(X_true[:3, :3].T @ X_est[:3, :3]))))
    return np.array(translation_mm), np.array(rotation_deg)


def main():
    poses = sample_marker_poses(24)
    for size in [(320, 240), (640, 480)]:
        for refine_edges in (False, True):
            errors, projected, times, lost, camera = corner_errors(size, poses,
                                                           refine_edges=refine_edges)
            norm = np.linalg.norm(errors, axis=-1).ravel()
            mean = errors.reshape(-1, 2).mean(axis=0)
            inward = np.mean(inward_errors(errors, projected))
            print(f"{size[0]}x{size[1]} {'edges ' if refine_edges else 'subpix'}: "
                  f"{len(poses) - lost}/{len(poses)} found; corner error median "
                  f"{np.median(norm):.3f} px, p95 {np.percentile(norm, 95):.3f} px, "
                  f"max {norm.max():.3f} px; mean vector ({mean[0]:+.3f}, "
                  f"{mean[1]:+.3f}) px; mean inward {inward:+.3f} px; detection "
                  f"{1e3 * np.median(times):.2f} ms median")
        if refine_edges and lost == 0:
            t_mm, r_deg = pose_errors(camera, poses, errors, projected)
            print(f"{size[0]}x{size[1]} pose  : translation median {np.median(t_mm):.2f}"
                  f" mm, max {t_mm.max():.2f} mm; rotation median "
                  f"{np.median(r_deg):.3f}°, max {r_deg.max():.3f}°")


if __name__ == "__main__":
    main()
