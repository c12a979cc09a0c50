"""The pan-tilt head (models/pan_tilt.urdf, drake_vs.scenes.pan_tilt) and its
kinematic station: the model's joints and limits as documented, the camera's pose
against a closed form, the camera Jacobian and the centroid's joint-space feature
Jacobian J_s = L_s ᶜX_N J(q) (34.35) against finite differences of poses and
projections, q = ∫ q̇, and one rendered view of the welded plate."""

import math

import numpy as np
import numpy.testing as npt
import pytest
from pydrake.common.schema import Transform
from pydrake.geometry import MakeRenderEngineVtk, RenderEngineVtkParams, SceneGraph
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.sensors import CameraConfig

from drake_vs.control.joint_space import feature_jacobian
from drake_vs.features.centroid import centroid_feature, centroid_interaction_matrix
from drake_vs.features.points import project_points
from drake_vs.models import ConfigureParser
from drake_vs.scenes.arm import TARGET_POINTS_O
from drake_vs.scenes.arm_station import POSITION_LIMIT_MARGIN, RENDERER_NAME
from drake_vs.scenes.pan_tilt import PAN_TILT_URL, AddPanTilt
from drake_vs.scenes.pan_tilt_station import AddPanTiltStation
from drake_vs.scenes.rgbd_camera import AddRgbdCamera, CameraModelFromConfig
from drake_vs.spatial import inverse_pose, se3_log, twist_transform
from drake_vs.systems import FeatureDetector, JointSpaceMapper

# The documented geometry, written out again: tilt axis 0.20 m above the base,
# camera 0.05 m in front of it.
TILT_AXIS_HEIGHT = 0.20
CAMERA_OFFSET = 0.05
LOWER_DEG = (-170.0, -90.0)
UPPER_DEG = (170.0, 30.0)
X_WB = RigidTransform(RollPitchYaw(0.0, 0.0, 0.7), [0.3, -0.2, 0.9])
# A few world points ~2 m in front of the head at X_WB, not coplanar.
P_B = np.array([[2.0, -0.2, 0.1], [2.1, 0.15, 0.35], [1.8, 0.05, -0.1],
                [2.3, -0.1, 0.4], [1.9, 0.3, 0.2]])
P_W = np.array([X_WB.multiply(p) for p in P_B])


@pytest.fixture(scope="module")
def head():
    plant = MultibodyPlant(0.0)
    instance = AddPanTilt(plant, X_WB=X_WB)
    plant.Finalize()
    return plant, instance, plant.CreateDefaultContext()


def _X_WC(plant, instance, context, q):
    plant.SetPositions(context, instance, q)
    return plant.GetFrameByName("camera_optical", instance).CalcPoseInWorld(
        context).GetAsMatrix4()


def _optical_axis_B(q_pan, q_tilt):
    """The documented forward direction of the camera in the base frame."""
    return np.array([math.cos(q_tilt) * math.cos(q_pan),
                     math.cos(q_tilt) * math.sin(q_pan), math.sin(q_tilt)])


def test_model_parses_with_two_limited_actuated_joints(head, capfd):
    plant, instance, _ = head
    assert plant.GetModelInstanceName(instance) == "pan_tilt"
    assert plant.num_positions(instance) == 2 and plant.num_velocities(instance) == 2
    joints = [plant.get_joint(i) for i in plant.GetJointIndices(instance)]
    moving = [j for j in joints if j.num_positions() > 0]
    assert [(j.name(), j.type_name()) for j in moving] == [("pan", "revolute"),
                                                          ("tilt", "revolute")]
    npt.assert_allclose(plant.GetPositionLowerLimits(), np.radians(LOWER_DEG), atol=1e-9)
    npt.assert_allclose(plant.GetPositionUpperLimits(), np.radians(UPPER_DEG), atol=1e-9)
    npt.assert_array_equal(plant.GetVelocityUpperLimits(), [2.0, 2.0])
    npt.assert_array_equal(plant.GetVelocityLowerLimits(), [-2.0, -2.0])
    actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices(instance)]
    assert sorted(a.joint().name() for a in actuators) == ["pan", "tilt"]
    assert all(0 < a.effort_limit() < math.inf for a in actuators)
    # The pan axis is the base's vertical axis; the tilt axis is horizontal at q = 0.
    pan, tilt = moving
    npt.assert_allclose(pan.revolute_axis(), [0, 0, 1], atol=1e-15)
    assert abs(tilt.revolute_axis()[2]) < 1e-15
    welded = {b.index() for b in plant.GetBodiesWeldedTo(plant.world_body())}
    assert plant.GetBodyByName("base_link", instance).index() in welded
    assert plant.GetBodyByName("pan_link", instance).index() not in welded
    context = plant.CreateDefaultContext()
    for i in plant.GetBodyIndices(instance):
        M = plant.get_body(i).CalcSpatialInertiaInBodyFrame(context)
        assert M.get_mass() > 0 and M.IsPhysicallyValid(), plant.get_body(i).name()
    assert 1.0 < plant.CalcTotalMass(context, [instance]) < 10.0
    # A fresh parse logs no warnings.
    capfd.readouterr()
    other = MultibodyPlant(0.0)
    ConfigureParser(Parser(other)).AddModelsFromUrl(PAN_TILT_URL)
    assert capfd.readouterr().err == ""


def test_camera_looks_along_base_x_at_zero_and_as_documented_elsewhere(head):
    plant, instance, context = head
    X_BW = X_WB.inverse().GetAsMatrix4()
    X_BC = X_BW @ _X_WC(plant, instance, context, [0.0, 0.0])
    # Drake's camera axes: +Z_C along +x_B, +X_C (right) along −y_B, +Y_C (down) −z_B.
    npt.assert_allclose(X_BC[:3, :3], [[0, 0, 1], [-1, 0, 0], [0, -1, 0]], atol=1e-15)
    npt.assert_allclose(X_BC[:3, 3], [CAMERA_OFFSET, 0, TILT_AXIS_HEIGHT], atol=1e-15)
    # A target straight ahead at the camera's height is centred, 2 m away.
    s, Z = project_points(inverse_pose(X_BC), [[2.0, 0.0, TILT_AXIS_HEIGHT]])
    npt.assert_allclose(s, [0, 0], atol=1e-15)
    assert Z[0] == pytest.approx(2.0 - CAMERA_OFFSET)
    rng = np.random.default_rng(3)
    for q in rng.uniform(np.radians(LOWER_DEG), np.radians(UPPER_DEG), size=(10, 2)):
        X_BC = X_BW @ _X_WC(plant, instance, context, q)
        axis = _optical_axis_B(*q)
        npt.assert_allclose(X_BC[:3, 2], axis, atol=1e-14)
        # The camera turns about the tilt axis, CAMERA_OFFSET in front of it.
        npt.assert_allclose(X_BC[:3, 3], [0, 0, TILT_AXIS_HEIGHT] + CAMERA_OFFSET * axis,
                            atol=1e-14)
        # No roll: the image's x axis stays horizontal.
        assert abs(X_BC[2, 0]) < 1e-14
    # Positive tilt looks up, positive pan to the left (+y_B).
    X_BC = X_BW @ _X_WC(plant, instance, context, [0.3, 0.2])
    assert X_BC[2, 2] > 0.1 and X_BC[1, 2] > 0.1


def _finite_difference_columns(f, q, h=1e-6):
    q = np.asarray(q, dtype=float)
    return np.column_stack([(f(q + h * e) - f(q - h * e)) / (2 * h)
                            for e in np.eye(q.size)])


@pytest.mark.parametrize("q", [(0.0, 0.0), (0.4, -0.3), (-1.2, 0.45), (2.5, -1.4)])
def test_camera_jacobian_against_finite_differences_of_the_pose(head, q):
    plant, instance, context = head
    frame = plant.GetFrameByName("camera_optical", instance)
    mapper = JointSpaceMapper(plant=plant, camera_frame=frame, model_instance=instance)
    J = mapper.CalcCameraJacobian(q)
    assert J.shape == (6, 2)
    X_WC0 = _X_WC(plant, instance, context, q)
    # The body twist of C, in C, (v, ω): se3_log(X_WC(q)⁻¹ X_WC(q + dq)) / dt.
    J_fd = _finite_difference_columns(
        lambda q1: se3_log(inverse_pose(X_WC0) @ _X_WC(plant, instance, context, q1)), q)
    npt.assert_allclose(J, J_fd, rtol=0, atol=1e-8)
    # The camera is off the joint axes: its twist has a linear part, and it is the
    # tilt link's Jacobian through the twist transform ᶜX_N, which is not I.
    assert np.abs(J[:3]).max() > 0.01
    tilt = plant.GetFrameByName("tilt_link", instance)
    J_N = JointSpaceMapper(plant=plant, camera_frame=tilt,
                           model_instance=instance).CalcCameraJacobian(q)
    plant.SetPositions(context, instance, q)
    X_CN = plant.CalcRelativeTransform(context, frame, tilt).GetAsMatrix4()
    V_CN = twist_transform(X_CN[:3, :3], X_CN[:3, 3])
    assert np.abs(V_CN - np.eye(6)).max() > 0.5
    npt.assert_allclose(feature_jacobian(np.eye(6), V_CN, J_N), J, atol=1e-14)
    assert np.abs(J_N - J).max() > 0.01


def _centroid_from_q(plant, instance, context, q):
    s, _ = project_points(inverse_pose(_X_WC(plant, instance, context, q)), P_W)
    return centroid_feature(s)


@pytest.mark.parametrize("q", [(0.0, 0.0), (0.15, -0.1), (-0.2, 0.25)])
def test_joint_space_feature_jacobian_against_finite_differences(head, q):
    plant, instance, context = head
    frame = plant.GetFrameByName("camera_optical", instance)
    J_vw = JointSpaceMapper(plant=plant, camera_frame=frame,
                            model_instance=instance).CalcCameraJacobian(q)
    s, Z = project_points(inverse_pose(_X_WC(plant, instance, context, q)), P_W)
    assert Z.min() > 1.0 and np.abs(s).max() < 0.5  # all in view
    J_s = feature_jacobian(centroid_interaction_matrix(s, Z), np.eye(6), J_vw)
    assert J_s.shape == (2, 2)
    J_fd = _finite_difference_columns(
        lambda q1: _centroid_from_q(plant, instance, context, q1), q)
    npt.assert_allclose(J_s, J_fd, rtol=0, atol=1e-8)
    # Panning moves the centroid mostly along x, tilting mostly along y: gaze
    # control is well conditioned here.
    assert abs(J_s[0, 0]) > 5 * abs(J_s[1, 0]) and abs(J_s[1, 1]) > 5 * abs(J_s[0, 1])


def _station_diagram(q_initial, **kwargs):
    builder = DiagramBuilder()
    station = AddPanTiltStation(builder, q_initial=q_initial, **kwargs)
    builder.ExportInput(station.velocity_command, "velocity_command")
    builder.ExportOutput(station.position, "position")
    builder.ExportOutput(station.scene_graph.get_query_output_port(), "query_object")
    return builder.Build(), station


def test_station_integrates_the_command_and_the_geometry_follows():
    q0 = np.array([0.2, -0.1])
    qdot = np.array([0.3, -0.15])
    diagram, station = _station_diagram(q0)
    assert station.desired_position is station.position
    npt.assert_array_equal(station.velocity_limits, [2.0, 2.0])
    npt.assert_allclose(station.position_lower_limits,
                        np.radians(LOWER_DEG) + POSITION_LIMIT_MARGIN, atol=1e-12)
    npt.assert_allclose(station.position_upper_limits,
                        np.radians(UPPER_DEG) - POSITION_LIMIT_MARGIN, atol=1e-12)
    assert station.plate_frame is None
    assert station.scene_graph.HasRenderer(RENDERER_NAME)
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    npt.assert_array_equal(diagram.GetOutputPort("position").Eval(context), q0)
    diagram.GetInputPort("velocity_command").FixValue(context, qdot)
    simulator.AdvanceTo(1.0)
    q = diagram.GetOutputPort("position").Eval(context)
    npt.assert_allclose(q, q0 + 1.0 * qdot, rtol=0, atol=1e-12)
    # The drawn camera box is where the plant's kinematics at q put it: the base 1 m
    # up, the tilt axis 0.2 m above the base, the camera pointing as documented.
    plant = station.plant
    tilt_body = plant.GetBodyByName("tilt_link", station.head)
    query = diagram.GetOutputPort("query_object").Eval(context)
    X_WT = query.GetPoseInWorld(plant.GetBodyFrameIdOrThrow(tilt_body.index()))
    npt.assert_allclose(X_WT.translation(), [0, 0, 1.0 + TILT_AXIS_HEIGHT], atol=1e-12)
    R_WT_expected = (RotationMatrix.MakeZRotation(q[0])
                     @ RotationMatrix.MakeYRotation(-q[1]))
    npt.assert_allclose(X_WT.rotation().matrix(), R_WT_expected.matrix(), atol=1e-12)


@pytest.mark.parametrize("q_initial", [[0.0], [0.0, 0.0, 0.0], [np.nan, 0.0],
                                       [3.0, 0.0], [0.0, 0.6], [0.0, -1.57]])
def test_station_rejects_bad_q_initial(q_initial):
    with pytest.raises(ValueError, match="q_initial"):
        AddPanTiltStation(DiagramBuilder(), q_initial=q_initial)


def test_station_registers_with_a_given_scene_graph():
    builder = DiagramBuilder()
    scene_graph = builder.AddNamedSystem("my_scene_graph", SceneGraph())
    scene_graph.AddRenderer(RENDERER_NAME, MakeRenderEngineVtk(RenderEngineVtkParams()))
    station = AddPanTiltStation(builder, q_initial=[0.0, 0.0], scene_graph=scene_graph)
    assert station.scene_graph is scene_graph
    assert not builder.HasSubsystemNamed("scene_graph")
    builder.Build()  # the head's pose port is fed
    # A bare SceneGraph gets the renderer.
    builder = DiagramBuilder()
    bare = builder.AddNamedSystem("scene_graph", SceneGraph())
    AddPanTiltStation(builder, q_initial=[0.0, 0.0], scene_graph=bare)
    assert bare.HasRenderer(RENDERER_NAME)


# The plate 1.5 m straight ahead of the camera at q = 0, facing it: X_O = X_C,
# Y_O = −Y_C, Z_O = −Z_C (the plate's documented facing pose).
CAMERA_AT_ZERO_W = np.array([CAMERA_OFFSET, 0.0, 1.0 + TILT_AXIS_HEIGHT])
X_WO = RigidTransform(RotationMatrix(np.array([[0.0, 0.0, -1.0],
                                               [-1.0, 0.0, 0.0],
                                               [0.0, 1.0, 0.0]])),
                      CAMERA_AT_ZERO_W + [1.5, 0.0, 0.0])


def test_rendered_camera_sees_the_plate_and_its_centroid_follows_pan():
    builder = DiagramBuilder()
    station = AddPanTiltStation(builder, q_initial=[0.0, 0.0], X_WO=X_WO)
    config = CameraConfig(name="head", width=320, height=240,
                          focal=CameraConfig.FovDegrees(y=30), depth=True,
                          z_near=0.05, z_far=4.0)
    config.X_PB = Transform(base_frame="pan_tilt::camera_optical")
    sensor = AddRgbdCamera(builder, config, plant=station.plant,
                           scene_graph=station.scene_graph)
    camera = CameraModelFromConfig(config)
    detector = FeatureDetector.AddToBuilder(builder, sensor, camera=camera)
    integrator = builder.GetSubsystemByName("pan_tilt_velocity_integrator")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    detector_context = detector.GetMyContextFromRoot(context)
    plant, head = station.plant, station.head
    plant_context = plant.CreateDefaultContext()
    centroids = {}
    for q_pan in (0.0, 0.08, -0.08):
        q = np.array([q_pan, 0.0])
        integrator.set_integral_value(integrator.GetMyMutableContextFromRoot(context), q)
        outputs = {name: detector.GetOutputPort(name).Eval(detector_context)
                   for name in ("features", "visibility", "depths", "status")}
        assert outputs["status"][0] == 0 and np.all(outputs["visibility"] == 1), q_pan
        plant.SetPositions(plant_context, head, q)
        X_CO = plant.CalcRelativeTransform(plant_context, station.camera_frame,
                                           station.plate_frame)
        s_true, Z_true = project_points(X_CO.GetAsMatrix4(), TARGET_POINTS_O)
        pixel_error = (outputs["features"] - s_true).reshape(-1, 2) * [camera.focal_x,
                                                                       camera.focal_y]
        assert np.abs(pixel_error).max() < 0.3, q_pan
        np.testing.assert_allclose(outputs["depths"], Z_true, rtol=0, atol=5e-3)
        centroids[q_pan] = centroid_feature(outputs["features"])
    # Straight ahead the plate is centred.
    npt.assert_allclose(centroids[0.0], [0, 0], atol=0.3 / camera.focal_x)
    # Panning left (q_pan > 0) moves the target to the right of the image (x̄ > 0),
    # panning right to the left; tilt is unchanged, so ȳ barely moves.
    assert centroids[0.08][0] > 0.05 and centroids[-0.08][0] < -0.05
    assert abs(centroids[0.08][1]) < 0.01 and abs(centroids[-0.08][1]) < 0.01
