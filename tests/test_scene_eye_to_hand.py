"""The eye-to-hand scene (34.9, Fig. 34.15b): the tool markers on the flange
(drake_vs/scenes/tool_markers.py, models/tool_markers.sdf), the arm station that
carries them (``tool_markers=True``), the fixed world camera
(drake_vs/scenes/world_camera.py) and the inverse kinematics that places the
markers in its view (drake_vs/scenes/eye_to_hand_ik.py).

Truth is the test's own: the markers' pose from the DH forward kinematics
(``viper850_forward_kinematics``) times the documented mount Trans_z(0.06), the
documented disk centres and colours, the pinhole projection written out here
(f = (h/2) / tan(fov_y/2), principal point at the image centre in Drake's pixel
convention), and the rendered depth image for what lies in front of a disk.
"""

import math

import numpy as np
import pytest
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.geometry import Cylinder, Role
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from drake_vs.loops.sensors import AddDiskCamera
from drake_vs.scenes.arm import (
    AddViper850, VIPER850_Q_READY, viper850_forward_kinematics)
from drake_vs.scenes.arm_station import AddArmStation
from drake_vs.scenes.eye_to_hand_ik import solve_tool_pose_ik
from drake_vs.scenes.rgbd_camera import CameraModelFromConfig
from drake_vs.scenes.tool_markers import (
    TOOL_MARKER_POINTS_M,
    VIPER850_X_6M,
    AddToolMarkers,
)
from drake_vs.scenes.world_camera import (
    EYE_TO_HAND_EYE_W,
    EYE_TO_HAND_X_WC,
    look_at,
    world_camera_config,
)
from fixtures_arm import pose_distance

WIDTH, HEIGHT, FOV_Y_DEG = 320, 240, 45.0
# The documented mount and disks (models/tool_markers.sdf's header).
X_6M_DOC = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.06], [0, 0, 0, 1.0]])
DISKS_M_DOC = [(-0.04, -0.04), (0.04, -0.04), (0.04, 0.04), (-0.04, 0.04)]
DISK_RGB_DOC = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0)]  # red, green, blue, yellow
# The goal: the markers facing the camera 0.7 m down its optical axis.
X_CM_GOAL = RigidTransform(RollPitchYaw(math.pi, 0.0, 0.0), [0.0, 0.0, 0.7])
# A pose where the arm's upper arm (link2, at the elbow) comes between the camera
# and the yellow disk (M3) while the face looks toward the camera (found by a
# search over rendered poses; the label image there shows link2 at M3's pixel).
Q_ELBOW_HIDES_YELLOW = np.array([0.18, -0.47, -0.34, 2.65, -2.07, -5.08])
# The ready pose with the wrist flipped (q5 = −90°): the plate faces up, away from
# the camera below it, and hides all four disks behind itself.
Q_FACE_AWAY = np.array(VIPER850_Q_READY) * [1, 1, 1, 1, -1, 1]


def _X_WM(q):
    """The markers' frame in the world by the DH kinematics (base = world)."""
    return viper850_forward_kinematics(q) @ X_6M_DOC


def _project(q, X_WC=EYE_TO_HAND_X_WC):
    """(uv (4, 2), Z (4,)) of the disk centres, by the pinhole written out."""
    p_M = np.array([[x, y, 0.0, 1.0] for x, y in DISKS_M_DOC])
    p_C = (np.linalg.inv(X_WC.GetAsMatrix4()) @ _X_WM(q) @ p_M.T).T[:, :3]
    f = (HEIGHT / 2) / math.tan(math.radians(FOV_Y_DEG) / 2)
    cu, cv = WIDTH / 2 - 0.5, HEIGHT / 2 - 0.5  # pixel (0, 0) centred at (0, 0)
    uv = np.column_stack([f * p_C[:, 0] / p_C[:, 2] + cu,
                          f * p_C[:, 1] / p_C[:, 2] + cv])
    return uv, p_C[:, 2]


def _facing(q, X_WC=EYE_TO_HAND_X_WC):
    """cos of the angle between the face's normal +Z_M and the way to the camera."""
    X = _X_WM(q)
    to_eye = X_WC.translation() - X[:3, 3]
    return float(X[:3, 2] @ to_eye / np.linalg.norm(to_eye))


# --- the model and its mount -------------------------------------------------------

def test_markers_sit_on_the_flange_at_the_documented_pose():
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    arm = AddViper850(plant)
    markers = AddToolMarkers(plant)
    plant.Finalize()
    np.testing.assert_allclose(VIPER850_X_6M, X_6M_DOC, atol=1e-15)
    np.testing.assert_allclose(TOOL_MARKER_POINTS_M,
                               [(x, y, 0.0) for x, y in DISKS_M_DOC], atol=1e-15)
    assert plant.num_positions() == 6  # welded: no joints of its own
    frame = plant.GetFrameByName("markers", markers)
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(7)
    for q in [VIPER850_Q_READY, np.zeros(6), *rng.uniform(-1.5, 1.5, (3, 6))]:
        plant.SetPositions(context, arm, q)
        X_WM = plant.CalcRelativeTransform(context, plant.world_frame(), frame)
        np.testing.assert_allclose(X_WM.GetAsMatrix4(), _X_WM(q), atol=1e-12)


def test_the_markers_disks_are_the_targets_colours_and_sizes():
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    AddViper850(plant)
    markers = AddToolMarkers(plant)
    plant.Finalize()
    inspector = scene_graph.model_inspector()
    body = plant.GetBodyByName("markers", markers)
    disks = {}
    for geometry in plant.GetVisualGeometriesForBody(body):
        if inspector.GetPerceptionProperties(geometry) is None:
            continue
        shape = inspector.GetShape(geometry)
        if isinstance(shape, Cylinder):
            rgba = inspector.GetPerceptionProperties(geometry).GetProperty(
                "phong", "diffuse")
            p = inspector.GetPoseInFrame(geometry).translation()
            disks[(round(p[0], 6), round(p[1], 6))] = (shape.radius(), p[2],
                                                       (rgba.r(), rgba.g(), rgba.b()))
    assert len(inspector.GetGeometries(
        plant.GetBodyFrameIdOrThrow(body.index()), Role.kPerception)) == 5
    assert sorted(disks) == sorted(DISKS_M_DOC)
    for (x, y), rgb in zip(DISKS_M_DOC, DISK_RGB_DOC):
        radius, z, color = disks[(x, y)]
        assert 0.012 <= radius <= 0.015 and z == 0.0
        assert color == rgb


# --- the station ------------------------------------------------------------------

def test_station_welds_the_markers_in_the_rendering_plant_only():
    builder = DiagramBuilder()
    station = AddArmStation(builder, X_WO=None, q_initial=VIPER850_Q_READY,
                            dynamics="dynamic", moving_target=True, tool_markers=True)
    assert station.plant.HasModelInstanceNamed("tool_markers")
    assert not station.dynamic_plant.HasModelInstanceNamed("tool_markers")
    assert station.marker_frame.name() == "markers"
    assert station.marker_frame.body().name() == "markers"
    context = station.plant.CreateDefaultContext()
    X_WM = station.plant.CalcRelativeTransform(
        context, station.plant.world_frame(), station.marker_frame)
    np.testing.assert_allclose(X_WM.GetAsMatrix4(), _X_WM(VIPER850_Q_READY),
                               atol=1e-12)

    plain = AddArmStation(DiagramBuilder(), X_WO=RigidTransform([0.48, 0, 0.005]),
                          q_initial=VIPER850_Q_READY)
    assert plain.marker_frame is None
    assert not plain.plant.HasModelInstanceNamed("tool_markers")
    with pytest.raises(ValueError, match="tool_markers"):
        AddArmStation(DiagramBuilder(), X_WO=None, q_initial=VIPER850_Q_READY,
                      moving_target=True, tool_markers=1)


# --- the world camera -------------------------------------------------------------

def test_look_at_uses_drakes_camera_axes():
    X_WC = look_at([0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    # Looking along +x with z up: right is −y, down is −z.
    np.testing.assert_allclose(X_WC.rotation().matrix(),
                               [[0, 0, 1], [-1, 0, 0], [0, -1, 0]], atol=1e-15)
    eye, target = np.array([1.0, -0.3, 0.2]), np.array([0.4, 0.2, 0.7])
    X_WC = look_at(eye, target)
    p_C = X_WC.inverse().multiply(target)
    np.testing.assert_allclose(p_C[:2], 0.0, atol=1e-12)
    assert p_C[2] == pytest.approx(np.linalg.norm(target - eye))
    # World up appears up in the image: a point above the target has v < 0 (y_C < 0).
    assert X_WC.inverse().multiply(target + [0, 0, 0.1])[1] < 0
    with pytest.raises(ValueError, match="up_W"):
        look_at([0, 0, 0], [0, 0, 1], [0, 0, 1])
    with pytest.raises(ValueError, match="p_W_target"):
        look_at([0, 0, 0], [0, 0, 0])
    with pytest.raises(ValueError, match="fov_y_deg"):
        world_camera_config(name="c", fov_y_deg=180.0)
    with pytest.raises(ValueError, match="z_far"):
        world_camera_config(name="c", z_near=1.0, z_far=0.5)


def test_default_camera_aims_at_the_ready_markers_from_below():
    X_WM = _X_WM(VIPER850_Q_READY)
    p_C = EYE_TO_HAND_X_WC.inverse().multiply(X_WM[:3, 3])
    np.testing.assert_allclose(p_C[:2], 0.0, atol=1e-9)
    assert 0.6 < p_C[2] < 0.9
    np.testing.assert_allclose(EYE_TO_HAND_X_WC.translation(), EYE_TO_HAND_EYE_W)
    assert _facing(VIPER850_Q_READY) > 0.6  # the face looks toward the camera


# --- rendering: the fixed camera detects the markers ------------------------------

@pytest.fixture(scope="module")
def scene():
    builder = DiagramBuilder()
    station = AddArmStation(builder, X_WO=None, q_initial=VIPER850_Q_READY,
                            moving_target=True, tool_markers=True)
    config = world_camera_config(name="fixed", width=WIDTH, height=HEIGHT,
                                 fov_y_deg=FOV_Y_DEG)
    sensor, detector, _ = AddDiskCamera(
        builder, config=config, camera=CameraModelFromConfig(config), plant=station.plant,
        scene_graph=station.scene_graph)
    builder.ExportInput(station.velocity_command, "velocity_command")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    diagram.GetInputPort("velocity_command").FixValue(context, np.zeros(6))
    integrator = diagram.GetSubsystemByName("velocity_integrator")

    def render(q):
        integrator.set_integral_value(integrator.GetMyMutableContextFromRoot(context),
                                      np.asarray(q, dtype=float))
        detector_context = detector.GetMyContextFromRoot(context)
        out = {name: detector.GetOutputPort(name).Eval(detector_context).copy()
               for name in ("pixels", "visibility", "status")}
        sensor_context = sensor.GetMyContextFromRoot(context)
        out["depth"] = np.squeeze(
            sensor.GetOutputPort("depth_image_32f").Eval(sensor_context).data).copy()
        out["X_WB"] = sensor.GetOutputPort("body_pose_in_world").Eval(sensor_context)
        return out

    return station, render


def _assert_detected_at_projection(out, q):
    assert out["status"][0] == 0
    np.testing.assert_array_equal(out["visibility"], 1.0)
    uv, Z = _project(q)
    assert np.all(Z > 0.3)
    np.testing.assert_allclose(out["pixels"].reshape(-1, 2), uv, atol=0.5)


def test_camera_detects_the_markers_at_the_ready_pose(scene):
    _, render = scene
    out = render(VIPER850_Q_READY)
    np.testing.assert_allclose(out["X_WB"].GetAsMatrix4(),
                               EYE_TO_HAND_X_WC.GetAsMatrix4(), atol=1e-12)
    _assert_detected_at_projection(out, VIPER850_Q_READY)


def test_ik_goal_and_a_start_10cm_30deg_away_are_seen(scene):
    station, render = scene
    q_goal = solve_tool_pose_ik(station.plant, station.arm, station.marker_frame,
                                X_CM_GOAL, EYE_TO_HAND_X_WC, VIPER850_Q_READY)
    X_CM_goal = np.linalg.inv(EYE_TO_HAND_X_WC.GetAsMatrix4()) @ _X_WM(q_goal)
    np.testing.assert_allclose(X_CM_goal, X_CM_GOAL.GetAsMatrix4(), atol=1e-6)
    assert np.all(q_goal >= station.position_lower_limits)
    assert np.all(q_goal <= station.position_upper_limits)
    _assert_detected_at_projection(render(q_goal), q_goal)
    # The start: 10 cm and 30° from the goal, about a tilted axis.
    axis = np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0)
    offset = RigidTransform(RotationMatrix(AngleAxis(math.radians(30.0), axis)),
                            [0.06, -0.05, 0.0583])
    X_CM_start = X_CM_GOAL.multiply(offset)
    distance, angle = pose_distance(X_CM_GOAL.GetAsMatrix4(), X_CM_start.GetAsMatrix4())
    assert distance == pytest.approx(0.1, abs=0.005)
    assert math.degrees(angle) == pytest.approx(30.0, abs=1e-6)
    q_start = solve_tool_pose_ik(station.plant, station.arm, station.marker_frame,
                                 X_CM_start, EYE_TO_HAND_X_WC, q_goal)
    np.testing.assert_allclose(np.linalg.inv(EYE_TO_HAND_X_WC.GetAsMatrix4())
                               @ _X_WM(q_start), X_CM_start.GetAsMatrix4(), atol=1e-6)
    _assert_detected_at_projection(render(q_start), q_start)


def test_ik_refuses_an_unreachable_pose_naming_the_field(scene):
    station, _ = scene
    too_far = RigidTransform(RollPitchYaw(math.pi, 0.0, 0.0), [0.0, 0.0, 2.5])
    with pytest.raises(ValueError, match=r"^eye_to_hand\.X_CM_start: .*cannot"):
        solve_tool_pose_ik(station.plant, station.arm, station.marker_frame, too_far,
                           EYE_TO_HAND_X_WC, VIPER850_Q_READY,
                           field="eye_to_hand.X_CM_start")
    # Within reach but not within the limits given: joint 1 held at 0 cannot
    # swing the markers 0.3 m sideways.
    sideways = X_CM_GOAL.multiply(RigidTransform([0.3, 0.0, 0.0]))
    lower = station.position_lower_limits.copy()
    upper = station.position_upper_limits.copy()
    lower[0] = upper[0] = 0.0
    with pytest.raises(ValueError, match=r"^X_CM_desired: .*joint1"):
        solve_tool_pose_ik(station.plant, station.arm, station.marker_frame, sideways,
                           EYE_TO_HAND_X_WC, VIPER850_Q_READY,
                           position_lower_limits=lower, position_upper_limits=upper)


def test_markers_hidden_by_the_arm_itself_are_reported_not_visible(scene):
    _, render = scene
    # The upper arm in front of the yellow disk; the face still looks at the camera.
    q = Q_ELBOW_HIDES_YELLOW
    uv, Z = _project(q)
    assert _facing(q) > 0.5
    assert np.all((uv > 20) & (uv < [WIDTH - 20, HEIGHT - 20]))  # all in the image
    out = render(q)
    depth_at = np.array([out["depth"][int(round(v)), int(round(u))] for u, v in uv])
    assert depth_at[3] < Z[3] - 0.2  # something of the arm is well in front of M3
    np.testing.assert_allclose(depth_at[:3], Z[:3], atol=0.02)  # the others seen
    np.testing.assert_array_equal(out["visibility"], [1, 1, 1, 0])
    assert out["status"][0] == 1
    # The wrist flipped: the plate faces away and hides every disk behind itself.
    uv, Z = _project(Q_FACE_AWAY)
    assert _facing(Q_FACE_AWAY) < -0.5
    assert np.all((uv > 20) & (uv < [WIDTH - 20, HEIGHT - 20])) and np.all(Z > 0.3)
    out = render(Q_FACE_AWAY)
    np.testing.assert_array_equal(out["visibility"], 0.0)
