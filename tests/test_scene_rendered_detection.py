"""The rendered arm scene end to end, one frame: the wrist camera sees the target
plate and the detector finds its four disks where the geometry says they are."""

import numpy as np
import pytest
from pydrake.common.schema import Transform
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.sensors import CameraConfig

from drake_vs.features.points import project_points
from drake_vs.models import ConfigureParser
from drake_vs.scenes.arm import TARGET_POINTS_O, VIPER850_Q_READY
from drake_vs.scenes.rgbd_camera import AddRgbdCamera, CameraModelFromConfig
from drake_vs.systems import FeatureDetector


def _render(q, width, height):
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, 0.0)
    parser = ConfigureParser(Parser(plant))
    parser.AddModels(url="package://drake_vs/arm_scene.dmd.yaml")
    plant.Finalize()
    config = CameraConfig(name="wrist", width=width, height=height,
                          focal=CameraConfig.FovDegrees(y=60), depth=True,
                          z_near=0.05, z_far=3.0)
    config.X_PB = Transform(base_frame="viper850::camera_optical")
    sensor = AddRgbdCamera(builder, config)
    camera = CameraModelFromConfig(config)
    detector = builder.AddSystem(FeatureDetector(camera=camera))
    builder.Connect(sensor.GetOutputPort("color_image"), detector.GetInputPort("color_image"))
    builder.Connect(sensor.GetOutputPort("depth_image_32f"),
                    detector.GetInputPort("depth_image_32f"))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyContextFromRoot(context)
    plant.SetPositions(plant_context, plant.GetModelInstanceByName("viper850"), q)
    X_CO = plant.CalcRelativeTransform(
        plant_context, plant.GetFrameByName("camera_optical"),
        plant.GetFrameByName("plate"))
    detector_context = detector.GetMyContextFromRoot(context)
    outputs = {name: detector.GetOutputPort(name).Eval(detector_context)
               for name in ("features", "pixels", "visibility", "depths", "status")}
    return outputs, X_CO, camera


@pytest.mark.parametrize("dq", [
    np.zeros(6),
    np.radians([4.0, -3.0, 5.0, 6.0, -8.0, 30.0]),
])
def test_detector_finds_the_disks_where_the_model_projects_them(dq):
    q = np.array(VIPER850_Q_READY) + dq
    outputs, X_CO, camera = _render(q, 320, 240)
    assert outputs["status"][0] == 0 and np.all(outputs["visibility"] == 1)
    s_true, Z_true = project_points(X_CO.GetAsMatrix4(), TARGET_POINTS_O)
    pixel_error = (outputs["features"] - s_true).reshape(-1, 2) * [camera.focal_x,
                                                                   camera.focal_y]
    # At 320×240 the disks are ~9 px across; the perspective bias of their
    # centroid is a small fraction of a pixel at these near-frontal views.
    assert np.abs(pixel_error).max() < 0.25
    # Depth from the depth image: the disk faces, ~0.5 mm in front of the plate.
    np.testing.assert_allclose(outputs["depths"], Z_true, rtol=0, atol=3e-3)


def test_detector_accuracy_over_a_sweep_of_poses_at_640x480():
    """Issue 3's bar: median error < 0.1 px against the projected disk centres."""
    rng = np.random.default_rng(7)
    errors = []
    for _ in range(8):
        q = np.array(VIPER850_Q_READY) + np.radians(rng.uniform(-6.0, 6.0, 6))
        outputs, X_CO, camera = _render(q, 640, 480)
        assert outputs["status"][0] == 0
        s_true, _ = project_points(X_CO.GetAsMatrix4(), TARGET_POINTS_O)
        error = (outputs["features"] - s_true).reshape(-1, 2) * [camera.focal_x,
                                                                 camera.focal_y]
        errors.extend(np.linalg.norm(error, axis=1))
    assert np.median(errors) < 0.1
    assert np.max(errors) < 0.3
