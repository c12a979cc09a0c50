"""The rendered camera agrees with the pinhole model the library computes with."""

import numpy as np
import pytest
from pydrake.common.schema import Transform
from pydrake.geometry import Rgba, Sphere
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.sensors import CameraConfig

from drake_vs.camera_model import RENDERED_PIXEL_OFFSET
from drake_vs.scenes.rgbd_camera import AddRgbdCamera, CameraModelFromConfig


def _scene(p_WS, *, camera_pose):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    body = plant.world_body()
    plant.RegisterVisualGeometry(
        body, RigidTransform(p_WS), Sphere(0.02), "ball", np.array([1.0, 0.0, 0.0, 1.0]))
    plant.Finalize()
    config = CameraConfig(
        name="test", width=320, height=240, focal=CameraConfig.FovDegrees(y=50),
        depth=True, z_near=0.05, z_far=5.0, background=Rgba(0.5, 0.5, 0.5, 1.0))
    config.X_PB = Transform(camera_pose)
    sensor = AddRgbdCamera(builder, config)
    diagram = builder.Build()
    return diagram, sensor, CameraModelFromConfig(config)


@pytest.mark.parametrize("p_WS", [[0.0, 0.0, 0.8], [0.12, -0.07, 0.9]])
def test_render_matches_pinhole_projection(p_WS):
    X_WC = RigidTransform()  # The camera at the world origin, looking along +Z.
    diagram, sensor, camera = _scene(p_WS, camera_pose=X_WC)
    context = diagram.CreateDefaultContext()
    sensor_context = sensor.GetMyContextFromRoot(context)
    rgba = sensor.GetOutputPort("color_image").Eval(sensor_context).data
    r, g, b = (rgba[..., i].astype(float) for i in range(3))
    red = r > 2.0 * (g + b) + 20.0  # Red however shaded; the grey background is not.
    assert red.sum() > 20
    v, u = np.nonzero(red)
    expected = camera.normalized_to_pixel(np.array(p_WS[:2]) / p_WS[2])
    # VTK draws the model's point (u, v) at pixel index (u − 0.5, v − 0.5): on the
    # axis, where the sphere's image is a centred disk, exactly so. Off the axis the
    # image is an ellipse whose centre sits slightly outward (< 0.15 px here).
    measured = np.array([u.mean(), v.mean()]) + RENDERED_PIXEL_OFFSET
    np.testing.assert_allclose(measured, expected, rtol=0, atol=0.15 if p_WS[0] else 1e-9)
    depth = np.squeeze(sensor.GetOutputPort("depth_image_32f").Eval(sensor_context).data)
    z = depth[int(round(expected[1])), int(round(expected[0]))]
    assert abs(z - (p_WS[2] - 0.02)) < 0.005  # The sphere's front surface.
    assert np.isinf(depth[0, 0])  # Background: too far.


def test_no_lcm_publishers_and_two_cameras_share_the_opt_out():
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, 0.0)
    plant.Finalize()
    for name in ("a", "b"):
        AddRgbdCamera(builder, CameraConfig(name=name, width=64, height=48, depth=True))
    names = [s.get_name() for s in builder.GetSystems()]
    assert "rgbd_sensor_a" in names and "rgbd_sensor_b" in names
    assert not any("LcmPublisher" in n or "image_to_lcm" in n for n in names)


def test_detector_added_to_a_sensor_checks_the_image_size_at_build_time():
    import dataclasses

    from pydrake.math import RigidTransform

    from drake_vs.scenes.arm import VIPER850_Q_READY
    from drake_vs.scenes.arm_station import AddArmStation
    from drake_vs.systems.feature_detector import FeatureDetector

    builder = DiagramBuilder()
    station = AddArmStation(builder, X_WO=RigidTransform([0.48, 0, 0]),
                            q_initial=VIPER850_Q_READY)
    config = CameraConfig(name="wrist", width=320, height=240, depth=True,
                          renderer_name="vtk",
                          X_PB=Transform(base_frame="viper850::camera_optical"))
    sensor = AddRgbdCamera(builder, config, plant=station.plant,
                           scene_graph=station.scene_graph)
    # Default: the sensor's own intrinsics.
    detector = FeatureDetector.AddToBuilder(builder, sensor)
    assert detector.camera == CameraModelFromConfig(config)
    # A model of another size is refused before anything is simulated.
    wrong = dataclasses.replace(detector.camera, width=640, height=480)
    with pytest.raises(ValueError, match="640×480.*320×240"):
        FeatureDetector.AddToBuilder(builder, sensor, camera=wrong, name="other")
    # A miscalibrated model of the right size is accepted.
    scaled = dataclasses.replace(detector.camera, focal_x=1.05 * detector.camera.focal_x)
    assert FeatureDetector.AddToBuilder(builder, sensor, camera=scaled,
                                        name="miscalibrated").camera == scaled
