"""LensDistortionStage (a lens after Drake's renderer) and the FeatureDetector's
removal of it with the calibrated coefficients, on the rendered arm scene."""

import cv2
import numpy as np
import pytest
from pydrake.common.schema import Transform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.sensors import CameraConfig, ImageDepth32F, ImageRgba8U

from drake_vs.camera_model import RENDERED_PIXEL_OFFSET, PinholeCamera
from drake_vs.models import ConfigureParser
from drake_vs.scenes.arm import VIPER850_Q_READY
from drake_vs.scenes.rgbd_camera import AddRgbdCamera, CameraModelFromConfig
from drake_vs.systems import FeatureDetector, LensDistortionStage
from drake_vs.vision import disks
from drake_vs.vision.disks import DEFAULT_COLORS
from drake_vs.vision.distortion import (
    LensDistortion,
    distort_image,
    distort_points,
    distortion_maps,
    remap_image,
    undistort_points,
)

# A barrel lens; k1 = −0.2 alone is invertible over the arm's 45° image.
BARREL = LensDistortion(k1=-0.2, k2=0.0, p1=5e-4, p2=-5e-4, k3=0.0)


def test_stage_outputs_distort_image_of_its_inputs():
    camera = PinholeCamera.FromFovY(96, 72, 45.0)
    stage = LensDistortionStage(camera, BARREL)
    context = stage.CreateDefaultContext()
    rng = np.random.default_rng(3)
    color = ImageRgba8U(96, 72)
    color.mutable_data[:] = rng.integers(0, 256, color.data.shape, dtype=np.uint8)
    depth = ImageDepth32F(96, 72)
    depth.mutable_data[:] = rng.uniform(0.3, 2.0, depth.data.shape).astype(np.float32)
    stage.GetInputPort("color_image").FixValue(context, color)
    assert stage.GetOutputPort("depth_image_32f").Eval(context).size() == 0
    stage.GetInputPort("depth_image_32f").FixValue(context, depth)
    out = stage.GetOutputPort("color_image").Eval(context)
    np.testing.assert_array_equal(
        out.data, distort_image(color.data, camera, BARREL, border_value=(0, 0, 0, 255)))
    # Its corners show points outside the ideal image: opaque black there.
    assert out.data[0, 0].tolist() == [0, 0, 0, 255]
    # Depth: nearest neighbour, so every output depth is one of the input's.
    out_depth = stage.GetOutputPort("depth_image_32f").Eval(context).data
    maps = distortion_maps(camera, BARREL)
    np.testing.assert_array_equal(
        out_depth, remap_image(depth.data, maps, nearest=True, border_value=np.inf))
    finite = np.isfinite(out_depth)
    # A barrel lens sees beyond the ideal image: the outer ~12% (measured) has no
    # depth; the rest are the input's depths, none blended.
    assert finite.mean() > 0.8 and np.isin(out_depth[finite], depth.data).all()


def test_stage_refuses_bad_coefficients_and_wrong_sizes():
    camera = PinholeCamera.FromFovY(96, 72, 60.0)
    with pytest.raises(ValueError, match=r"LensDistortionStage distortion\.k1: .*"
                                         r"not invertible"):
        LensDistortionStage(camera, LensDistortion(k1=-0.2))
    with pytest.raises(ValueError, match=r"LensDistortionStage distortion\.p2: must"):
        LensDistortionStage(camera, LensDistortion(p2=np.nan))
    stage = LensDistortionStage(camera, LensDistortion(k1=0.1))
    context = stage.CreateDefaultContext()
    stage.GetInputPort("color_image").FixValue(context, ImageRgba8U(90, 72))
    with pytest.raises(ValueError, match="color_image is 90×72, the camera model 96×72"):
        stage.GetOutputPort("color_image").Eval(context)


def _detections_of_rendered_frame(q, width, height, distortion):
    """One rendered frame of the arm's plate, detected three ways: the ideal
    image, the distorted image with the removal, and without it."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, 0.0)
    ConfigureParser(Parser(plant)).AddModels(url="package://drake_vs/arm_scene.dmd.yaml")
    plant.Finalize()
    config = CameraConfig(name="wrist", width=width, height=height,
                          focal=CameraConfig.FovDegrees(y=45), depth=True,
                          z_near=0.05, z_far=3.0)
    config.X_PB = Transform(base_frame="viper850::camera_optical")
    sensor = AddRgbdCamera(builder, config)
    camera = CameraModelFromConfig(config)
    stage = builder.AddSystem(LensDistortionStage(camera, distortion))
    detectors = {
        "ideal": FeatureDetector(camera=camera),
        "removed": FeatureDetector(camera=camera, distortion=distortion),
        "raw": FeatureDetector(camera=camera),
    }
    for name, detector in detectors.items():
        builder.AddSystem(detector)
        source = sensor if name == "ideal" else stage
        for port in ("color_image", "depth_image_32f"):
            builder.Connect(source.GetOutputPort(port), detector.GetInputPort(port))
    for port in ("color_image", "depth_image_32f"):
        builder.Connect(sensor.GetOutputPort(port), stage.GetInputPort(port))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant.SetPositions(plant.GetMyContextFromRoot(context),
                       plant.GetModelInstanceByName("viper850"), q)
    result = {}
    for name, detector in detectors.items():
        detector_context = detector.GetMyContextFromRoot(context)
        result[name] = {port: detector.GetOutputPort(port).Eval(detector_context)
                        for port in ("features", "pixels", "status", "depths",
                                     "depth_valid")}
    return result, camera


def _lens_bias_of_disk(ideal_image, color, ideal_uv, camera, distortion):
    """Where the removal should put a disk relative to its ideal centroid.

    The lens maps the disk's ideal area (its binary mask in the ideal image)
    onto a region whose centroid is the area-weighted mean of the distorted
    points, weighted by the lens's Jacobian determinant (by central
    differences); undistorting that centroid is not the ideal centroid, by a
    second-order amount ∝ (disk radius)². This is the part of the removal's
    error that no per-point undistortion can remove.
    """
    hsv = cv2.cvtColor(np.ascontiguousarray(ideal_image[..., :3]), cv2.COLOR_RGB2HSV)
    _, labels = cv2.connectedComponents((color.mask(hsv) > 0).astype(np.uint8))
    i, j = np.round(ideal_uv - RENDERED_PIXEL_OFFSET).astype(int)
    rows, cols = np.nonzero(labels == labels[j, i])
    p = np.column_stack([cols, rows]) + RENDERED_PIXEL_OFFSET
    h = 1e-3
    d_du = (distort_points(p + [h, 0], camera, distortion)
            - distort_points(p - [h, 0], camera, distortion)) / (2 * h)
    d_dv = (distort_points(p + [0, h], camera, distortion)
            - distort_points(p - [0, h], camera, distortion)) / (2 * h)
    area = d_du[:, 0] * d_dv[:, 1] - d_du[:, 1] * d_dv[:, 0]
    centroid = (distort_points(p, camera, distortion) * area[:, None]).sum(0) / area.sum()
    return undistort_points(centroid, camera, distortion) - p.mean(axis=0)


@pytest.mark.parametrize("dq_deg", [
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    # Turned so that two disks sit towards a corner, where the lens moves most.
    [12.0, -6.0, 4.0, 0.0, 8.0, 20.0],
])
def test_detector_removes_the_lens_distortion_of_a_rendered_frame(dq_deg, monkeypatch):
    images = []  # The frames the detectors see, ideal first.
    detect = disks.detect_disks  # FeatureDetector looks it up at call time.
    monkeypatch.setattr(disks, "detect_disks",
                        lambda rgb, *a, **k: images.append(rgb.copy()) or detect(
                            rgb, *a, **k))
    q = np.array(VIPER850_Q_READY) + np.radians(dq_deg)
    result, camera = _detections_of_rendered_frame(q, 640, 480, BARREL)
    assert all(r["status"][0] == 0 for r in result.values())
    ideal = result["ideal"]["pixels"].reshape(-1, 2)
    removed = result["removed"]["pixels"].reshape(-1, 2)
    raw = result["raw"]["pixels"].reshape(-1, 2)
    # Without the removal the centroids are where the lens moved them (up to
    # 10 px at the corner pose, 1.2 px near the centre at 640×480).
    raw_error = np.linalg.norm(raw - ideal, axis=1)
    assert raw_error.max() > (5.0 if any(dq_deg) else 1.0)
    np.testing.assert_allclose(raw, distort_points(ideal, camera, BARREL),
                               rtol=0, atol=0.25)
    # With it: the lens's own bias of each ~35 px disk, 0.05 px near the
    # centre and up to 0.17 px at the corner pose (measured), and resampling's
    # hundredths of a pixel (measured ≤ 0.011 px beyond the bias).
    bias = np.array([_lens_bias_of_disk(images[0], color, uv, camera, BARREL)
                     for color, uv in zip(DEFAULT_COLORS, ideal)])
    np.testing.assert_allclose(removed - ideal, bias, rtol=0, atol=0.03)
    removed_error = np.linalg.norm(removed - ideal, axis=1)
    assert removed_error.max() < (0.2 if any(dq_deg) else 0.1)
    np.testing.assert_allclose(result["removed"]["features"],
                               camera.pixel_to_normalized(removed).reshape(-1))
    # The depth is read at the detected (distorted) centroid of the distorted
    # depth image: the same surface.
    np.testing.assert_allclose(result["removed"]["depths"], result["ideal"]["depths"],
                               rtol=0, atol=2e-3)
