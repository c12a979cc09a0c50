"""The moving target plate and the occluder (drake_vs/scenes/moving_target.py) on
the arm station's rendering SceneGraph: the wrist camera sees the plate where its
pose port puts it, and a box in front of a disk hides it from the detector."""

import math

import numpy as np
import pytest
from pydrake.common.schema import Transform
from pydrake.geometry import Role
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.sensors import CameraConfig

from drake_vs.features.points import project_points
from drake_vs.loops.sensors import AddDiskCamera
from drake_vs.models import ConfigureParser
from drake_vs.scenes.arm import TARGET_POINTS_O, VIPER850_Q_READY
from drake_vs.scenes.arm_station import RENDERER_NAME, AddArmStation
from drake_vs.scenes.moving_target import AddMovingTarget, AddOccluder
from drake_vs.scenes.rgbd_camera import CameraModelFromConfig
from drake_vs.systems import FreeBodyPositions
from drake_vs.systems.target_trajectory_source import (
    ConstantVelocityMotion,
    FixedMotion,
    TargetTrajectorySource,
)

# The plate on the floor under the camera of the ready pose (models/arm_scene.dmd.yaml).
X_WO_START = RigidTransform([0.48, 0.0, 0.005])
# 5 cm/s along x_O, 3 cm/s along y_O, 0.3 rad/s about z_O: still facing the camera.
PLATE_TWIST = [0.05, 0.03, 0.0, 0.0, 0.0, 0.3]
CAMERA = CameraConfig(name="wrist", width=320, height=240,
                      focal=CameraConfig.FovDegrees(y=60), depth=True, z_near=0.05,
                      z_far=3.0, renderer_name=RENDERER_NAME,
                      renderer_class="RenderEngineVtk",
                      X_PB=Transform(base_frame="viper850::camera_optical"))


def _scene(*, occluder_motion=None, X_WB_start=None, size=(0.06, 0.06, 0.004)):
    builder = DiagramBuilder()
    station = AddArmStation(builder, X_WO=None, q_initial=VIPER850_Q_READY,
                            moving_target=True)
    source = builder.AddNamedSystem("target_motion", TargetTrajectorySource(
        ConstantVelocityMotion(PLATE_TWIST), X_WO_START))
    target = AddMovingTarget(builder, scene_graph=station.scene_graph,
                             X_WO=source.GetOutputPort("X_WO"))
    if occluder_motion is not None:
        occluder_source = builder.AddNamedSystem(
            "occluder_motion", TargetTrajectorySource(occluder_motion, X_WB_start))
        AddOccluder(builder, scene_graph=station.scene_graph,
                    X_WB=occluder_source.GetOutputPort("X_WO"), size=size)
    camera = CameraModelFromConfig(CAMERA)
    _, detector, _ = AddDiskCamera(builder, config=CAMERA, camera=camera,
                                   plant=station.plant, scene_graph=station.scene_graph)
    builder.ExportInput(station.velocity_command, "velocity_command")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    diagram.GetInputPort("velocity_command").FixValue(context, np.zeros(6))
    X_WC = station.plant.CalcRelativeTransform(
        station.plant.CreateDefaultContext(), station.plant.world_frame(),
        station.camera_frame)
    return station, target, source, detector, diagram, context, camera, X_WC


def _detect(detector, context, t):
    context.SetTime(t)
    detector_context = detector.GetMyContextFromRoot(context)
    return {name: detector.GetOutputPort(name).Eval(detector_context)
            for name in ("features", "visibility", "status")}


def test_the_camera_sees_the_plate_where_its_pose_port_puts_it():
    station, target, source, detector, _, context, camera, X_WC = _scene()
    seen = []
    for t in (0.0, 0.6):
        outputs = _detect(detector, context, t)
        assert outputs["status"][0] == 0 and np.all(outputs["visibility"] == 1)
        # Independent truth: a constant body twist (v in the xy plane, ω about z)
        # turns the plate by ωt on a circle: p = ∫₀ᵗ R_z(ωs) v ds in closed form.
        (vx, vy), w = PLATE_TWIST[:2], PLATE_TWIST[5]
        c, s = math.cos(w * t), math.sin(w * t)
        X_WO = X_WO_START.multiply(RigidTransform(
            RollPitchYaw(0, 0, w * t),
            [(s * vx + (c - 1) * vy) / w, ((1 - c) * vx + s * vy) / w, 0.0]))
        np.testing.assert_allclose(source.CalcPoseAt(t).GetAsMatrix4(),
                                   X_WO.GetAsMatrix4(), atol=1e-12)
        s_true, _ = project_points(X_WC.inverse().multiply(X_WO).GetAsMatrix4(),
                                   TARGET_POINTS_O)
        pixel_error = (outputs["features"] - s_true).reshape(-1, 2) * [
            camera.focal_x, camera.focal_y]
        # The bound of the welded plate's rendered test (near-frontal, 320×240).
        assert np.abs(pixel_error).max() < 0.25
        seen.append(outputs["features"].reshape(-1, 2) * [camera.focal_x,
                                                          camera.focal_y])
    # It moved: every disk by > 3 px (12× the bound above), three of them by > 10.
    moved = np.sort(np.linalg.norm(seen[1] - seen[0], axis=1))
    assert moved[0] > 3.0 and moved[1] > 10.0
    # The station has no plate of its own; the moving one is the target's plant's.
    assert station.plate_frame is None
    assert not station.plant.HasFrameNamed("plate")
    assert target.frame.name() == "plate" and target.plant.HasFrameNamed("plate")


def test_the_dynamic_station_has_no_plate_either():
    station = AddArmStation(DiagramBuilder(), X_WO=None, q_initial=VIPER850_Q_READY,
                            dynamics="dynamic", moving_target=True)
    assert station.plate_frame is None
    for plant in (station.plant, station.dynamic_plant):
        assert not plant.HasFrameNamed("plate")
        assert not plant.HasModelInstanceNamed("target_plate")
    # The default station keeps its welded plate (in both plants).
    station = AddArmStation(DiagramBuilder(), X_WO=X_WO_START,
                            q_initial=VIPER850_Q_READY, dynamics="dynamic")
    assert station.plate_frame.name() == "plate"
    assert station.dynamic_plant.HasFrameNamed("plate")


def _geometry_table(scene_graph, plant, body):
    """{name: (shape, its sizes, pose in the body, roles, diffuse rgba)} of a body."""
    inspector = scene_graph.model_inspector()
    table = {}
    for geometry in inspector.GetGeometries(plant.GetBodyFrameIdOrThrow(body.index())):
        shape = inspector.GetShape(geometry)
        sizes = tuple(round(getattr(shape, attribute)(), 12) for attribute in (
            "width", "depth", "height", "radius", "length") if hasattr(shape, attribute))
        roles = tuple(inspector.GetProperties(geometry, role) is not None
                      for role in (Role.kProximity, Role.kIllustration, Role.kPerception))
        rgba = []
        for role in (Role.kIllustration, Role.kPerception):
            properties = inspector.GetProperties(geometry, role)
            if properties is not None:
                rgba.append(tuple(properties.GetProperty("phong", "diffuse").rgba))
        pose = inspector.GetPoseInFrame(geometry).GetAsMatrix4().round(12)
        table[inspector.GetName(geometry)] = (type(shape).__name__, sizes,
                                              pose.tobytes(), roles, tuple(rgba))
    return table


def test_the_moving_plate_has_exactly_the_welded_plates_geometry():
    builder = DiagramBuilder()
    welded = AddArmStation(builder, X_WO=X_WO_START, q_initial=VIPER850_Q_READY)
    welded_table = _geometry_table(welded.scene_graph, welded.plant,
                                   welded.plant.GetBodyByName("plate"))
    station, target, *_ = _scene()
    moving_table = _geometry_table(station.scene_graph, target.plant, target.body)
    assert len(welded_table) == 6  # the plate's box (visual + collision) and 4 disks.
    assert moving_table == welded_table
    # Registered under the target's own source, not the station plant's.
    assert target.plant.get_source_id() != station.plant.get_source_id()
    assert station.scene_graph.model_inspector().GetName(
        target.plant.get_source_id()) == "moving_target_plant"


def test_free_body_positions_are_the_quaternion_then_the_position():
    plant = MultibodyPlant(0.0)
    ConfigureParser(Parser(plant)).AddModels(url="package://drake_vs/target_plate.sdf")
    plant.Finalize()
    system = FreeBodyPositions(plant=plant, body=plant.GetBodyByName("plate"))
    X = RigidTransform(RollPitchYaw(0.3, -0.2, 2.5), [0.4, -0.1, 0.7])
    q = system.CalcPositions(X)
    # Independent truth: the quaternion of R from its trace (w > 0 branch).
    R = X.rotation().matrix()
    w = 0.5 * math.sqrt(1.0 + np.trace(R))
    xyz = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / (4 * w)
    expected = np.concatenate([[w], xyz, X.translation()])
    np.testing.assert_allclose(q * np.sign(q[0]), expected, atol=1e-12)
    with pytest.raises(ValueError, match="finalized"):
        FreeBodyPositions(plant=MultibodyPlant(0.0), body=plant.GetBodyByName("plate"))
    welded = MultibodyPlant(0.0)
    ConfigureParser(Parser(welded)).AddModels(url="package://drake_vs/target_plate.sdf")
    welded.WeldFrames(welded.world_frame(), welded.GetFrameByName("plate"))
    welded.Finalize()
    with pytest.raises(ValueError, match="not a free"):
        FreeBodyPositions(plant=welded, body=welded.GetBodyByName("plate"))


def test_the_occluder_hides_the_disk_it_is_in_front_of():
    # Independent placement: halfway along the ray from the camera to disk 0 (red)
    # at t = 0, moving off sideways at 0.5 m/s in world y.
    arm = AddArmStation(DiagramBuilder(), X_WO=None, q_initial=VIPER850_Q_READY,
                        moving_target=True)
    X_WC = arm.plant.CalcRelativeTransform(arm.plant.CreateDefaultContext(),
                                           arm.plant.world_frame(), arm.camera_frame)
    p_W0 = X_WO_START.multiply(TARGET_POINTS_O[0])
    X_WB_start = RigidTransform(0.5 * (X_WC.translation() + p_W0))
    station, _, _, detector, _, context, _, _ = _scene(
        occluder_motion=ConstantVelocityMotion([0.0, -0.5, 0.0, 0.0, 0.0, 0.0]),
        X_WB_start=X_WB_start)
    outputs = _detect(detector, context, 0.0)
    np.testing.assert_array_equal(outputs["visibility"], [0, 1, 1, 1])
    assert outputs["status"][0] == 1
    # At t = 0.6 s it is 0.3 m away (the plate has moved too): all four are seen.
    outputs = _detect(detector, context, 0.6)
    np.testing.assert_array_equal(outputs["visibility"], [1, 1, 1, 1])


def test_bad_arguments_raise():
    builder = DiagramBuilder()
    station = AddArmStation(builder, X_WO=None, q_initial=VIPER850_Q_READY,
                            moving_target=True)
    source = builder.AddSystem(TargetTrajectorySource(FixedMotion(), X_WO_START))
    kwargs = dict(scene_graph=station.scene_graph)
    with pytest.raises(ValueError, match="X_WO: .*must carry a RigidTransform"):
        AddMovingTarget(builder, X_WO=source.GetOutputPort("V_WO"), **kwargs)
    with pytest.raises(ValueError, match="X_WO: must be an output port"):
        AddMovingTarget(builder, X_WO=X_WO_START, **kwargs)
    with pytest.raises(ValueError, match="scene_graph: must be a SceneGraph"):
        AddMovingTarget(builder, scene_graph=station.plant,
                        X_WO=source.GetOutputPort("X_WO"))
    with pytest.raises(ValueError, match="name: must be a non-empty string"):
        AddMovingTarget(builder, X_WO=source.GetOutputPort("X_WO"), name="", **kwargs)
    AddMovingTarget(builder, X_WO=source.GetOutputPort("X_WO"), **kwargs)
    with pytest.raises(ValueError, match="name: 'moving_target' is already used"):
        AddMovingTarget(builder, X_WO=source.GetOutputPort("X_WO"), **kwargs)
    for size in ([0.1, 0.1], [0.1, 0.0, 0.1], [0.1, np.inf, 0.1]):
        with pytest.raises(ValueError, match="AddOccluder size"):
            AddOccluder(builder, X_WB=source.GetOutputPort("X_WO"), size=size, **kwargs)
    with pytest.raises(ValueError, match="X_WB: .*must carry a RigidTransform"):
        AddOccluder(builder, X_WB=source.GetOutputPort("V_WO"), size=[0.1] * 3,
                    **kwargs)
    with pytest.raises(ValueError, match="X_WO: must be None with moving_target"):
        AddArmStation(DiagramBuilder(), X_WO=X_WO_START, q_initial=VIPER850_Q_READY,
                      moving_target=True)
    with pytest.raises(ValueError, match="moving_target: must be True or False"):
        AddArmStation(DiagramBuilder(), X_WO=X_WO_START, q_initial=VIPER850_Q_READY,
                      moving_target="yes")
