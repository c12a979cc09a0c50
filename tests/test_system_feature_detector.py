"""FeatureDetector: the disk detector as a Drake system, on synthetic images."""

import numpy as np
import numpy.testing as npt
import pytest
from pydrake.systems.sensors import ImageDepth32F, ImageRgba8U

import drake_vs.vision.disks as disks
from drake_vs.camera_model import PinholeCamera
from drake_vs.systems.feature_detector import FeatureDetector
from test_vision_disks import four_disk_image

CAMERA = PinholeCamera(320, 240, 290.0, 290.0, 159.5, 119.5)
CENTRES = np.array([[80.3, 60.7], [240.6, 60.2], [80.1, 180.4], [240.8, 180.9]])
OUTPUTS = ("features", "pixels", "visibility", "depths", "depth_valid", "status")


def rgba_image(rgb):
    image = ImageRgba8U(rgb.shape[1], rgb.shape[0])
    image.mutable_data[:, :, :3] = rgb
    image.mutable_data[:, :, 3] = 255
    return image


def make(rgb, depth=None, **kwargs):
    system = FeatureDetector(camera=CAMERA, pixel_offset=0.0, **kwargs)
    context = system.CreateDefaultContext()
    system.GetInputPort("color_image").FixValue(context, rgba_image(rgb))
    if depth is not None:
        image = ImageDepth32F(depth.shape[1], depth.shape[0])
        image.mutable_data[:, :, 0] = depth
        system.GetInputPort("depth_image_32f").FixValue(context, image)
    return system, context


def outputs(system, context):
    return {name: system.GetOutputPort(name).Eval(context) for name in OUTPUTS}


def test_ports():
    system = FeatureDetector(camera=CAMERA, pixel_offset=0.0)
    assert system.num_points == 4
    assert [system.get_input_port(i).get_name()
            for i in range(system.num_input_ports())] == ["color_image",
                                                          "depth_image_32f"]
    sizes = {system.get_output_port(i).get_name(): system.get_output_port(i).size()
             for i in range(system.num_output_ports())}
    assert sizes == {"features": 8, "pixels": 8, "visibility": 4, "depths": 4,
                     "depth_valid": 4, "status": 1}
    with pytest.raises(TypeError):
        FeatureDetector(camera=None)
    with pytest.raises(ValueError):
        FeatureDetector(camera=CAMERA, min_area_px=0)
    for name, value in (("min_area_px", np.nan), ("max_aspect", -6.0),
                        ("max_aspect", np.inf), ("depth_radius_px", 0.0)):
        with pytest.raises(ValueError, match=f"^FeatureDetector {name}: "):
            FeatureDetector(camera=CAMERA, **{name: value})


def test_features_are_normalised_centroids():
    system, context = make(four_disk_image(320, 240, CENTRES, 9.0, value=90))
    out = outputs(system, context)
    npt.assert_allclose(out["pixels"], CENTRES.reshape(-1), atol=0.1)
    npt.assert_allclose(out["features"],
                        CAMERA.pixel_to_normalized(CENTRES).reshape(-1),
                        atol=0.1 / CAMERA.focal_x)
    npt.assert_array_equal(out["visibility"], np.ones(4))
    npt.assert_array_equal(out["status"], [0.0])
    # No depth image: depths 0 and flagged invalid, visibility unaffected.
    npt.assert_array_equal(out["depths"], np.zeros(4))
    npt.assert_array_equal(out["depth_valid"], np.zeros(4))


def test_order_follows_colours_not_positions():
    permutation = [3, 2, 0, 1]                     # red goes where yellow was, ...
    moved = CENTRES[permutation]
    system, context = make(four_disk_image(320, 240, moved, 9.0))
    pixels = system.GetOutputPort("pixels").Eval(context).reshape(-1, 2)
    npt.assert_allclose(pixels, moved, atol=0.1)


def test_missing_disk_sets_visibility_and_status():
    rgb = four_disk_image(320, 240, CENTRES, 9.0, skip=("green",))
    depth = np.full((240, 320), 0.7, np.float32)
    system, context = make(rgb, depth)
    out = outputs(system, context)
    npt.assert_array_equal(out["visibility"], [1, 0, 1, 1])
    npt.assert_array_equal(out["status"], [1.0])
    npt.assert_array_equal(out["features"][2:4], [0.0, 0.0])
    npt.assert_array_equal(out["pixels"][2:4], [0.0, 0.0])
    npt.assert_allclose(out["depths"], [0.7, 0.0, 0.7, 0.7], rtol=1e-6)
    npt.assert_array_equal(out["depth_valid"], [1, 0, 1, 1])


def test_depths_skip_zero_and_inf_holes():
    depth = np.full((240, 320), 0.9, np.float32)
    depth[:, 160:] = 0.6
    u, v = np.rint(CENTRES[0]).astype(int)
    depth[v - 1:v + 2, u] = 0.0                     # too close
    depth[v, u - 1:u + 2] = np.inf                  # too far
    u, v = np.rint(CENTRES[3]).astype(int)
    depth[v - 4:v + 5, u - 4:u + 5] = np.inf        # nothing valid around it
    system, context = make(four_disk_image(320, 240, CENTRES, 9.0), depth)
    out = outputs(system, context)
    npt.assert_allclose(out["depths"], [0.9, 0.6, 0.9, 0.0], rtol=1e-6)
    npt.assert_array_equal(out["depth_valid"], [1, 1, 1, 0])
    npt.assert_array_equal(out["visibility"], np.ones(4))


def test_one_detection_per_context(monkeypatch):
    calls = []
    original = disks.detect_disks

    def counting(*args, **kwargs):
        calls.append(1)
        return original(*args, **kwargs)

    monkeypatch.setattr(disks, "detect_disks", counting)
    rgb = four_disk_image(320, 240, CENTRES, 9.0)
    system, context = make(rgb, np.full((240, 320), 0.7, np.float32))
    outputs(system, context)
    outputs(system, context)
    assert len(calls) == 1
    # A new image invalidates the cache: one more detection.
    system.GetInputPort("color_image").FixValue(context, rgba_image(rgb[:, ::-1]))
    outputs(system, context)
    assert len(calls) == 2


def test_black_image_gives_no_nan():
    depth = np.full((240, 320), np.inf, np.float32)
    depth[::2] = np.nan
    system, context = make(np.zeros((240, 320, 3), np.uint8), depth)
    out = outputs(system, context)
    for name, value in out.items():
        assert np.all(np.isfinite(value)), name
    npt.assert_array_equal(out["visibility"], np.zeros(4))
    npt.assert_array_equal(out["features"], np.zeros(8))
    npt.assert_array_equal(out["status"], [1.0])


def test_wrong_image_size_raises():
    system = FeatureDetector(camera=CAMERA, pixel_offset=0.0)
    context = system.CreateDefaultContext()
    system.GetInputPort("color_image").FixValue(context, ImageRgba8U(100, 80))
    with pytest.raises(ValueError, match="camera model"):
        system.GetOutputPort("features").Eval(context)


def test_abstract_port_types():
    system = FeatureDetector(camera=CAMERA, pixel_offset=0.0)
    assert isinstance(system.GetInputPort("color_image").Allocate().get_value(),
                      ImageRgba8U)
    assert isinstance(system.GetInputPort("depth_image_32f").Allocate().get_value(),
                      ImageDepth32F)


def test_pixel_offset_shifts_pixels_and_features_together():
    """Rendered images (RenderEngineVtk) need RENDERED_PIXEL_OFFSET added to the
    pixel indices: the default. Both outputs move by it, consistently."""
    from drake_vs.camera_model import RENDERED_PIXEL_OFFSET

    rgb = four_disk_image(320, 240, CENTRES, 9.0)
    results = []
    for detector in (FeatureDetector(camera=CAMERA), FeatureDetector(camera=CAMERA, pixel_offset=0.0)):
        context = detector.CreateDefaultContext()
        detector.GetInputPort("color_image").FixValue(context, rgba_image(rgb))
        results.append(outputs(detector, context))
    shifted, plain = results
    npt.assert_allclose(shifted["pixels"] - plain["pixels"], RENDERED_PIXEL_OFFSET,
                        rtol=0, atol=1e-12)
    npt.assert_allclose(
        shifted["features"],
        CAMERA.pixel_to_normalized(shifted["pixels"].reshape(-1, 2)).ravel(),
        rtol=0, atol=1e-12)
