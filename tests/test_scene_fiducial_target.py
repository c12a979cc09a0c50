"""The rendered fiducial plate: its generated texture renders upright, the
detector finds the tag's corners where the model projects them, the half-pixel
convention (camera_model.RENDERED_PIXEL_OFFSET) leaves no bias, the tag's pose
follows from them, and FiducialDetector outputs them as point features."""

import pathlib

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from drake_vs.camera_model import RENDERED_PIXEL_OFFSET
from drake_vs.estimation.square_pnp import (
    choose_square_marker_pose, estimate_square_marker_poses)
from drake_vs.features.points import project_points
from drake_vs.scenes.fiducial_target import (
    CACHE_ENV,
    TAG_PLATE_LINK,
    AddFiducialTarget,
    FiducialCameraScene,
    inward_errors,
    marker_corners_O,
    sample_marker_poses,
    write_fiducial_model,
)
from drake_vs.spatial import theta_u_from_rotation
from drake_vs.vision.fiducials import detect_markers

TAG = "apriltag_36h11"
MARKER_ID = 7
POSES = sample_marker_poses(24)


def _projected_pixels(scene, X_CO):
    s, _ = project_points(X_CO.GetAsMatrix4(), scene.corners_O)
    return scene.camera.normalized_to_pixel(s.reshape(-1, 2))


@pytest.fixture(scope="module", params=[(320, 240), (640, 480)], ids=str)
def rendered(request):
    """The 24 poses rendered at one size: (errors of the edge-refined corners,
    errors of OpenCV's sub-pixel corners alone, projected corners), each
    (24, 4, 2) px, errors being detected + RENDERED_PIXEL_OFFSET − projected,
    and the camera model."""
    scene = FiducialCameraScene(image_size=request.param, marker_id=MARKER_ID)
    refined, subpix, projected = [], [], []
    for X_CO in POSES:
        image = scene.render(X_CO)
        uv_true = _projected_pixels(scene, X_CO)
        for refine_edges, errors in ((True, refined), (False, subpix)):
            detections = detect_markers(image, TAG, [MARKER_ID],
                                        refine_edges=refine_edges)
            assert detections.all_found, X_CO
            errors.append(detections.corners[0] + RENDERED_PIXEL_OFFSET - uv_true)
        projected.append(uv_true)
    return np.array(refined), np.array(subpix), np.array(projected), scene.camera


def test_rendered_corners_come_within_a_tenth_of_a_pixel_of_the_projection(rendered):
    """A first measurement over these 24 poses (0.3–0.8 m, tilts to 30°) gave
    median 0.038 / 0.014 px and max 0.40 / 0.41 px at 320×240 / 640×480
    (benchmarks/bench_fiducials.py); OpenCV's sub-pixel corners alone gave
    median 0.34 / 0.30 px, max 0.86 / 0.90 px."""
    refined, subpix, _, _ = rendered
    norm = np.linalg.norm(refined, axis=-1)
    assert np.median(norm) < 0.1
    assert norm.max() < 0.6
    assert np.median(np.linalg.norm(subpix, axis=-1)) > 2 * np.median(norm)


def test_no_half_pixel_bias_is_left(rendered):
    """The mean error vector over 96 corners is ≈ 0 (measured ≤ 0.004 px); with
    the offset left out it would be (−0.5, −0.5), the convention's half pixel."""
    refined, _, _, _ = rendered
    mean = refined.reshape(-1, 2).mean(axis=0)
    assert np.all(np.abs(mean) < 0.05)
    np.testing.assert_allclose(mean - RENDERED_PIXEL_OFFSET, [-0.5, -0.5], atol=0.05)


def test_the_edge_refined_square_is_not_too_small(rendered):
    """A zero mean error vector hides a square found too small (every corner
    inward cancels): OpenCV's sub-pixel corners sit 0.29 / 0.23 px inward on
    average, the edge-refined ones 0.012 / −0.003 px."""
    refined, subpix, projected, _ = rendered
    assert abs(np.mean(inward_errors(refined, projected))) < 0.05
    assert np.mean(inward_errors(subpix, projected)) > 0.15


def test_the_tag_pose_from_the_rendered_corners(rendered):
    """IPPE_SQUARE on the detected corners, no previous pose. Measured over the
    24 poses: median 0.24 mm / 0.34° at 320×240, 0.03 mm / 0.04° at 640×480, max
    rotation error 2.1° / 1.3° (never the mirror solution, which is 2 × the tilt
    away); 2 of 24 frames at 320×240 are reported ambiguous."""
    refined, _, projected, camera = rendered
    translation_mm, rotation_deg = [], []
    for X_CO, detected in zip(POSES, projected + refined):
        result = estimate_square_marker_poses(camera.pixel_to_normalized(detected), 0.1)
        choice = choose_square_marker_pose(result)
        X_true = X_CO.GetAsMatrix4()
        translation_mm.append(1e3 * np.linalg.norm(choice.X_CO[:3, 3] - X_true[:3, 3]))
        rotation_deg.append(np.degrees(np.linalg.norm(
            theta_u_from_rotation(X_true[:3, :3].T @ choice.X_CO[:3, :3]))))
    bound_mm, bound_deg = (0.5, 0.7) if camera.width == 320 else (0.1, 0.1)
    assert np.median(translation_mm) < bound_mm
    assert np.median(rotation_deg) < bound_deg
    assert np.max(rotation_deg) < 3.0


def test_the_texture_renders_upright_with_the_printed_corner_order():
    """Facing the camera unrolled, the printed top-left corner is the image's
    top-left: the texture is neither mirrored nor turned."""
    scene = FiducialCameraScene(image_size=(320, 240), marker_id=MARKER_ID)
    X_CO = RigidTransform(RollPitchYaw(np.pi, 0.0, 0.0), [0.0, 0.0, 0.5])
    corners = detect_markers(scene.render(X_CO), TAG, [MARKER_ID]).corners[0]
    u, v = corners[:, 0], corners[:, 1]
    assert u[0] < u[1] and v[0] < v[3] and u[3] < u[2] and v[1] < v[2]
    # Edges along the pixel rows and columns of a renderer that samples pixel
    # centres are found only to within half a pixel (the sweep's poses are rolled).
    np.testing.assert_allclose(corners + RENDERED_PIXEL_OFFSET,
                               _projected_pixels(scene, X_CO), atol=0.5)
    # Another id is not in the scene: reported missing, not guessed.
    assert detect_markers(scene.render(X_CO), TAG, [8]).missing == (8,)


def test_the_marker_corners_are_opencvs_order_in_O():
    corners = marker_corners_O(0.1)
    np.testing.assert_array_equal(corners[0], [-0.05, 0.05, 0.0])  # Top-left: −X, +Y.
    np.testing.assert_array_equal(corners[2], [0.05, -0.05, 0.0])


def test_the_model_is_generated_in_the_cache_folder_and_welds(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    sdf = pathlib.Path(write_fiducial_model("aruco_4x4_50", 3, 0.08))
    assert sdf.is_relative_to(tmp_path)
    assert {p.name for p in sdf.parent.iterdir()} == {"tag.sdf", "tag.obj", "tag.mtl",
                                                     "tag.png"}
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, 0.0)
    X_WO = RigidTransform([0.1, 0.2, 0.3])
    AddFiducialTarget(plant, dictionary="aruco_4x4_50", marker_id=3, marker_size=0.08,
                      X_WO=X_WO)
    plant.Finalize()
    context = plant.CreateDefaultContext()
    body = plant.GetBodyByName(TAG_PLATE_LINK)
    np.testing.assert_array_equal(
        plant.EvalBodyPoseInWorld(context, body).translation(), [0.1, 0.2, 0.3])


@pytest.mark.parametrize("kwargs, field", [
    (dict(dictionary="april", marker_id=0, marker_size=0.1), "april"),
    (dict(dictionary=TAG, marker_id=600, marker_size=0.1), "marker id"),
    (dict(dictionary=TAG, marker_id=0, marker_size=0.0), "marker_size"),
    (dict(dictionary=TAG, marker_id=0, marker_size=float("nan")), "marker_size"),
    (dict(dictionary=TAG, marker_id=0, marker_size=0.1, border_cells=-1), "border_cells"),
])
def test_bad_model_arguments_are_a_one_line_value_error(kwargs, field):
    with pytest.raises(ValueError) as error:
        write_fiducial_model(kwargs.pop("dictionary"), kwargs.pop("marker_id"),
                             kwargs.pop("marker_size"), **kwargs)
    assert field in str(error.value) and "\n" not in str(error.value)


def _detector_outputs(X_CO, ids, image_size=(640, 480)):
    """FiducialDetector's outputs on one rendering of the plate welded at X_CO in
    front of a camera at the world origin."""
    from drake_vs.scenes.rgbd_camera import AddRgbdCamera, frame_camera_config
    from drake_vs.systems.fiducial_detector import FiducialDetector

    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, 0.0)
    AddFiducialTarget(plant, dictionary=TAG, marker_id=MARKER_ID, marker_size=0.1,
                      X_WO=X_CO)
    plant.Finalize()
    config = frame_camera_config(name="cam", image_size=image_size, fov_y_deg=60.0,
                                 base_frame="world", z_far=5.0)
    sensor = AddRgbdCamera(builder, config)
    detector = FiducialDetector.AddToBuilder(builder, sensor, dictionary=TAG, ids=ids)
    diagram = builder.Build()
    context = detector.GetMyContextFromRoot(diagram.CreateDefaultContext())
    return {name: detector.GetOutputPort(name).Eval(context)
            for name in ("features", "pixels", "visibility", "depths", "depth_valid",
                         "status")}, detector.camera


@pytest.mark.parametrize("pose", [0, 5, 11])
def test_fiducial_detector_gives_the_projected_corners_and_their_depths(pose):
    X_CO = POSES[pose]
    outputs, camera = _detector_outputs(X_CO, [MARKER_ID])
    assert outputs["status"][0] == 0 and np.all(outputs["visibility"] == 1)
    s_true, Z_true = project_points(X_CO.GetAsMatrix4(), marker_corners_O(0.1))
    error_px = (outputs["features"] - s_true).reshape(-1, 2) * camera.focal_x
    assert np.abs(error_px).max() < 0.6  # The sweep's max, 0.41 px.
    np.testing.assert_allclose(outputs["pixels"].reshape(-1, 2),
                               camera.normalized_to_pixel(s_true.reshape(-1, 2)),
                               atol=0.6)
    # The plate's depth around each corner, the plane sampled ±2 px away.
    assert np.all(outputs["depth_valid"] == 1)
    np.testing.assert_allclose(outputs["depths"], Z_true, atol=3e-3)


def test_fiducial_detector_reports_a_marker_not_in_the_scene():
    outputs, _ = _detector_outputs(POSES[0], [8, MARKER_ID])
    assert outputs["status"][0] == 1
    np.testing.assert_array_equal(outputs["visibility"], [0] * 4 + [1] * 4)
    assert np.all(outputs["features"][:8] == 0) and np.all(outputs["depths"][:4] == 0)
    assert all(np.all(np.isfinite(v)) for v in outputs.values())


@pytest.mark.parametrize("kwargs, field", [
    (dict(dictionary="tag36h11"), "tag36h11"),
    (dict(ids=(1000,)), "marker id"),
    (dict(ids=()), "ids"),
    (dict(ids=(3, 3)), "ids"),
    (dict(depth_radius_px=0.0), "depth_radius_px"),
])
def test_fiducial_detector_bad_arguments_are_a_one_line_value_error(kwargs, field):
    from drake_vs.camera_model import PinholeCamera
    from drake_vs.systems.fiducial_detector import FiducialDetector

    camera = PinholeCamera.FromFovY(320, 240, 60.0)
    with pytest.raises(ValueError) as error:
        FiducialDetector(camera=camera, **kwargs)
    assert field in str(error.value) and "\n" not in str(error.value)


def test_two_tags_go_in_one_plant(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, 0.0)
    for marker_id, x in ((1, -0.1), (2, 0.1)):
        AddFiducialTarget(plant, dictionary=TAG, marker_id=marker_id, marker_size=0.05,
                          X_WO=RigidTransform([x, 0.0, 0.0]))
    plant.Finalize()
    assert plant.HasModelInstanceNamed(f"fiducial_{TAG}_1")
    assert plant.HasModelInstanceNamed(f"fiducial_{TAG}_2")
