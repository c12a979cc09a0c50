"""The wheeled base drawn in a SceneGraph (drake_vs/scenes/wheeled_base.py): its
geometry follows UnicycleBase's pose ports, and an RgbdSensor mounted on the
camera frame of its small plant renders the target plate, whose disks the
FeatureDetector finds where the pinhole model projects them."""

import copy
import math

import numpy as np
import pytest
from pydrake.common.schema import Transform
from pydrake.common.value import AbstractValue
from pydrake.geometry import MakeRenderEngineVtk, RenderEngineVtkParams, SceneGraph
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource
from pydrake.systems.sensors import CameraConfig

from drake_vs.features.points import project_points
from drake_vs.loops.sensors import AddDiskCamera
from drake_vs.scenes.arm import TARGET_POINTS_O
from drake_vs.scenes.moving_target import AddMovingTarget
from drake_vs.scenes.rgbd_camera import CameraModelFromConfig
from drake_vs.scenes.wheeled_base import (
    AddWheeledBaseGeometry,
    AddWheeledBaseGeometryFor,
)
from drake_vs.systems import UnicycleBase

D, H = 0.2, 0.6  # The pan axis' offset and the mast's height.
P_WC = np.array([0.5, 0.0, H])  # Where the camera looks at the plate from.
# The plate 1.5 m in front of a camera at P_WC looking along x_W, facing it
# (z_O towards the camera), turned 0.1 rad in its plane, slightly off-centre.
X_CO = RigidTransform(RotationMatrix.MakeXRotation(math.pi).multiply(
    RotationMatrix.MakeZRotation(0.1)), [0.05, -0.03, 1.5])
CAMERA = CameraConfig(name="mast", width=640, height=480,
                      focal=CameraConfig.FovDegrees(y=45), depth=True, z_near=0.05,
                      z_far=5.0, renderer_name="vtk", renderer_class="RenderEngineVtk")


def _state_for_camera(theta, pan):
    """The base state that puts the camera at P_WC with heading θ + q_pan."""
    return (P_WC[0] - D * math.cos(theta), P_WC[1] - D * math.sin(theta), theta, pan)


@pytest.fixture(scope="module")
def scene():
    builder = DiagramBuilder()
    scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
    scene_graph.AddRenderer("vtk", MakeRenderEngineVtk(RenderEngineVtkParams()))
    base = builder.AddNamedSystem("base", UnicycleBase(
        period=0.05, pan_offset=D, mast_height=H,
        initial_state=_state_for_camera(0.0, 0.0)))
    command = builder.AddNamedSystem("command", ConstantVectorSource(np.zeros(3)))
    builder.Connect(command.get_output_port(), base.get_command_input_port())
    geometry = AddWheeledBaseGeometryFor(builder, scene_graph=scene_graph, base=base)
    X_WC = base.GetOutputPort("X_WC").Eval(base.CreateDefaultContext())
    np.testing.assert_allclose(X_WC.translation(), P_WC, atol=1e-15)
    plate = builder.AddNamedSystem("plate_pose", ConstantValueSource(
        AbstractValue.Make(X_WC.multiply(X_CO))))
    AddMovingTarget(builder, scene_graph=scene_graph, X_WO=plate.get_output_port())
    config = copy.copy(CAMERA)
    config.X_PB = Transform(base_frame=geometry.camera_base_frame)
    camera = CameraModelFromConfig(config)
    sensor, detector, _ = AddDiskCamera(builder, config=config, camera=camera,
                                        plant=geometry.camera_plant,
                                        scene_graph=scene_graph)
    diagram = builder.Build()
    return dict(diagram=diagram, base=base, geometry=geometry, sensor=sensor,
                detector=detector, camera=camera, scene_graph=scene_graph,
                X_WO=X_WC.multiply(X_CO))


def _look(scene, state):
    context = scene["diagram"].CreateDefaultContext()
    scene["base"].GetMyContextFromRoot(context).SetDiscreteState(np.asarray(state))
    detector_context = scene["detector"].GetMyContextFromRoot(context)
    outputs = {name: scene["detector"].GetOutputPort(name).Eval(detector_context)
               for name in ("features", "visibility", "status")}
    return context, outputs


@pytest.mark.parametrize("theta, pan", [(0.0, 0.0),
                                        (math.radians(-40), math.radians(40)),
                                        (2.0, -2.0)])
def test_the_mast_camera_sees_the_plate_disks_from_1_5_m(scene, theta, pan):
    # The same camera pose from three base poses (the redundancy of the pan).
    context, outputs = _look(scene, _state_for_camera(theta, pan))
    assert outputs["status"][0] == 0 and np.all(outputs["visibility"] == 1)
    s_true, _ = project_points(X_CO.GetAsMatrix4(), TARGET_POINTS_O)
    camera = scene["camera"]
    pixel_error = (outputs["features"] - s_true).reshape(-1, 2) * [camera.focal_x,
                                                                   camera.focal_y]
    assert np.abs(pixel_error).max() < 0.3  # 640×480, disks ≈ 8 px in radius.


def test_the_plate_40_degrees_off_axis_is_seen_only_once_the_pan_turns_to_it(scene):
    # Base and camera heading −40°: the plate is 40° to the left of the optical
    # axis, outside the 28.9° half field of view.
    _, outputs = _look(scene, _state_for_camera(math.radians(-40), 0.0))
    assert np.all(outputs["visibility"] == 0)
    _, outputs = _look(scene, _state_for_camera(math.radians(-40), math.radians(40)))
    assert np.all(outputs["visibility"] == 1)


def test_the_geometry_and_the_sensor_follow_the_pose_ports(scene):
    state = (0.3, -0.7, 2.2, -0.6)
    context, _ = _look(scene, state)
    base, geometry, scene_graph = scene["base"], scene["geometry"], scene["scene_graph"]
    base_context = base.GetMyContextFromRoot(context)
    query = scene_graph.get_query_output_port().Eval(
        scene_graph.GetMyContextFromRoot(context))
    for part, port in ((geometry.base, "X_WB"), (geometry.camera, "X_WC")):
        frame_id = part.plant.GetBodyFrameIdOrThrow(part.body.index())
        np.testing.assert_allclose(
            query.GetPoseInWorld(frame_id).GetAsMatrix4(),
            base.GetOutputPort(port).Eval(base_context).GetAsMatrix4(), atol=1e-12)
    sensor = scene["sensor"]
    np.testing.assert_allclose(
        sensor.GetOutputPort("body_pose_in_world").Eval(
            sensor.GetMyContextFromRoot(context)).GetAsMatrix4(),
        base.GetOutputPort("X_WC").Eval(base_context).GetAsMatrix4(), atol=1e-12)
    assert geometry.camera_base_frame == "wheeled_base::camera"
    assert geometry.camera_plant.HasFrameNamed("camera")
    # The chassis, two wheels, the housing and the mast are drawn.
    inspector = query.inspector()
    names = {inspector.GetName(g) for g in inspector.GetAllGeometryIds()}
    for name in ("chassis", "right_wheel", "left_wheel", "housing", "mast"):
        assert any(n.endswith(name) for n in names), (name, names)


def _ports():
    builder = DiagramBuilder()
    scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
    base = builder.AddNamedSystem("base", UnicycleBase(period=0.05))
    return builder, scene_graph, base


@pytest.mark.parametrize("kwargs, field", [
    (dict(wheel_radius=0.0), "wheel_radius"),
    (dict(axle_width=-0.4), "axle_width"),
    (dict(mast_height=0.2), "mast_height"),  # Below the chassis' top.
    (dict(name=""), "name"),
])
def test_bad_geometry_arguments_are_refused_naming_the_field(kwargs, field):
    builder, scene_graph, base = _ports()
    with pytest.raises(ValueError, match=f"AddWheeledBaseGeometry {field}:"):
        AddWheeledBaseGeometry(builder, scene_graph=scene_graph,
                               X_WB=base.GetOutputPort("X_WB"),
                               X_WC=base.GetOutputPort("X_WC"), **kwargs)


def test_bad_ports_and_a_used_name_are_refused():
    builder, scene_graph, base = _ports()
    with pytest.raises(ValueError, match="Geometry X_WC:.*RigidTransform"):
        AddWheeledBaseGeometry(builder, scene_graph=scene_graph,
                               X_WB=base.GetOutputPort("X_WB"),
                               X_WC=base.GetOutputPort("state"))
    with pytest.raises(ValueError, match="AddWheeledBaseGeometry scene_graph:"):
        AddWheeledBaseGeometry(builder, scene_graph=None,
                               X_WB=base.GetOutputPort("X_WB"),
                               X_WC=base.GetOutputPort("X_WC"))
    AddWheeledBaseGeometryFor(builder, scene_graph=scene_graph, base=base)
    with pytest.raises(ValueError, match="AddWheeledBaseGeometry name:.*already used"):
        AddWheeledBaseGeometryFor(builder, scene_graph=scene_graph, base=base)
    with pytest.raises(ValueError, match="AddWheeledBaseGeometryFor base:"):
        AddWheeledBaseGeometryFor(builder, scene_graph=scene_graph, base=None)
