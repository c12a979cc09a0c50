"""The shipped models (models/*.urdf, *.sdf) and their builders in drake_vs.scenes.arm.

Truth here is independent of the library: the Viper 850 forward kinematics is written
out again from the public DH parameters (a1 = 0.075, a2 = 0.365, a3 = 0.090,
d1 = 0.335, d4 = 0.405, d6 = 0.080 m) and checked against closed forms derived by hand
(wrist centre, flange axis) and hand-computed poses; limits are the robot's datasheet
values in degrees; the target's points and colours are the documented ones.
"""

import colorsys
import math

import numpy as np
import pytest

from pydrake.geometry import Role
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.multibody.tree import PdControllerGains
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_vs.models import ConfigureParser
from drake_vs.scenes.arm import (
    AddFloor, AddTarget, AddViper850, VIPER850_Q_READY, viper850_forward_kinematics)

A1, A2, A3 = 0.075, 0.365, 0.090
D1, D4, D6 = 0.335, 0.405, 0.080
CAMERA_OFFSET = 0.05  # camera_optical is 0.05 m along z6 from the flange.
LOWER_DEG = [-170, -190, -29, -190, -120, -360]
UPPER_DEG = [170, 45, 256, 190, 120, 360]
SQUARE_O = [(-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.1)]
COLOR_HUES_DEG = [0, 120, 240, 60]  # red, green, blue, yellow


def _dh(theta, d, a, alpha):
    """Rot_z(θ) Trans_z(d) Trans_x(a) Rot_x(α), written out."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct],
                     [st, ct * ca, -ct * sa, a * st],
                     [0, sa, ca, d],
                     [0, 0, 0, 1.0]])


def _fk_reference(q):
    """0T6 from the documented table: (θ_i, d_i, a_i, α_i)."""
    h = math.pi / 2
    steps = [(q[0], D1, A1, -h), (q[1], 0, A2, 0), (q[2] + math.pi, 0, A3, -h),
             (q[3], D4, 0, h), (q[4], 0, 0, -h), (q[5] + math.pi, D6, 0, 0)]
    T = np.eye(4)
    for step in steps:
        T = T @ _dh(*step)
    return T


def _wrist_centre_closed_form(q):
    """Wrist centre of an elbow-offset arm, by hand: r = a1 + a2 c2 − a3 c23 + d4 s23."""
    c23, s23 = math.cos(q[1] + q[2]), math.sin(q[1] + q[2])
    r = A1 + A2 * math.cos(q[1]) - A3 * c23 + D4 * s23
    return np.array([r * math.cos(q[0]), r * math.sin(q[0]),
                     D1 - A2 * math.sin(q[1]) + A3 * s23 + D4 * c23])


def _new_plant(time_step=0.0):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step)
    parser = Parser(plant)
    ConfigureParser(parser)
    return builder, plant, scene_graph, parser


def _random_q(rng, n):
    lo, hi = np.radians(LOWER_DEG), np.radians(UPPER_DEG)
    return rng.uniform(lo, hi, size=(n, 6))


@pytest.fixture(scope="module")
def arm():
    builder, plant, scene_graph, parser = _new_plant()
    instance = AddViper850(plant, parser)
    plant.Finalize()
    return plant, instance, plant.CreateDefaultContext()


def test_reference_fk_matches_hand_poses():
    # Guards the test's own reference against a slip in the table.
    T0 = _fk_reference(np.zeros(6))
    np.testing.assert_allclose(T0[:3, :3], np.eye(3), atol=1e-15)
    np.testing.assert_allclose(T0[:3, 3], [A1 + A2 - A3, 0, D1 + D4 + D6], atol=1e-15)
    T_ready = _fk_reference(VIPER850_Q_READY)  # upper arm up, forearm fwd, flange down
    np.testing.assert_allclose(T_ready[:3, 2], [0, 0, -1], atol=1e-15)
    np.testing.assert_allclose(T_ready[:3, 3], [A1 + D4, 0, D1 + A2 + A3 - D6], atol=1e-15)
    for q in _random_q(np.random.default_rng(7), 20):
        T = _fk_reference(q)
        # The flange lies d6 along z6 beyond the wrist centre (spherical wrist).
        np.testing.assert_allclose(T[:3, 3] - D6 * T[:3, 2], _wrist_centre_closed_form(q),
                                   atol=1e-12)
        np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-12)


def test_arm_parses_with_six_revolute_actuated_joints(arm, capfd):
    plant, instance, _ = arm
    assert plant.GetModelInstanceName(instance) == "viper850"
    joints = [plant.get_joint(i) for i in plant.GetJointIndices(instance)]
    revolute = [j for j in joints if j.type_name() == "revolute"]
    assert [j.name() for j in revolute] == [f"joint{i}" for i in range(1, 7)]
    assert plant.num_positions(instance) == 6 and plant.num_velocities(instance) == 6
    actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices(instance)]
    assert len(actuators) == 6
    assert sorted(a.joint().name() for a in actuators) == [j.name() for j in revolute]
    assert all(a.effort_limit() > 0 and math.isfinite(a.effort_limit()) for a in actuators)
    for name in ("base_link", "link6"):
        plant.GetBodyByName(name, instance)
    # base_link is welded to the world by AddViper850.
    welded = {b.index() for b in plant.GetBodiesWeldedTo(plant.world_body())}
    assert plant.GetBodyByName("base_link", instance).index() in welded
    assert plant.GetBodyByName("link1", instance).index() not in welded
    # A fresh parse logs no warnings (unsupported tags would be reported on stderr).
    capfd.readouterr()
    _, plant2, _, parser2 = _new_plant()
    parser2.AddModelsFromUrl("package://drake_vs/viper850.urdf")
    plant2.Finalize()
    err = capfd.readouterr().err
    assert "warn" not in err.lower(), err


def test_arm_limits(arm):
    plant, instance, _ = arm
    np.testing.assert_allclose(plant.GetPositionLowerLimits(), np.radians(LOWER_DEG),
                               rtol=0, atol=1e-9)
    np.testing.assert_allclose(plant.GetPositionUpperLimits(), np.radians(UPPER_DEG),
                               rtol=0, atol=1e-9)
    v_hi, v_lo = plant.GetVelocityUpperLimits(), plant.GetVelocityLowerLimits()
    assert np.all(v_hi > 0) and np.all(np.isfinite(v_hi))
    np.testing.assert_array_equal(v_lo, -v_hi)
    assert np.all((v_hi > 1.0) & (v_hi < 20.0))  # a few rad/s, like the real arm


def test_forward_kinematics_matches_dh(arm):
    plant, instance, ctx = arm
    base = plant.GetFrameByName("base_link", instance)
    link6 = plant.GetFrameByName("link6", instance)
    for q in _random_q(np.random.default_rng(0), 20):
        plant.SetPositions(ctx, instance, q)
        X = plant.CalcRelativeTransform(ctx, base, link6).GetAsMatrix4()
        T = _fk_reference(q)
        # No fixed transforms: base_link = DH frame 0 and link6 = DH frame 6.
        np.testing.assert_allclose(X, T, rtol=0, atol=1e-9)
        np.testing.assert_allclose(viper850_forward_kinematics(q), T, rtol=0, atol=1e-12)


def test_base_weld_pose():
    _, plant, _, parser = _new_plant()
    X_WB = RigidTransform(RollPitchYaw(0.0, 0.0, 0.7), [0.2, -0.3, 0.1])
    instance = AddViper850(plant, parser, X_WB=X_WB)
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    q = _random_q(np.random.default_rng(3), 1)[0]
    plant.SetPositions(ctx, instance, q)
    X_W6 = plant.GetFrameByName("link6", instance).CalcPoseInWorld(ctx).GetAsMatrix4()
    np.testing.assert_allclose(X_W6, X_WB.GetAsMatrix4() @ _fk_reference(q), atol=1e-9)


def test_camera_optical_frame(arm):
    plant, instance, ctx = arm
    cam = plant.GetFrameByName("camera_optical", instance)
    link6 = plant.GetFrameByName("link6", instance)
    assert cam.body().name() == "link6"
    X_6C = cam.GetFixedPoseInBodyFrame()
    np.testing.assert_allclose(X_6C.translation(), [0, 0, CAMERA_OFFSET], atol=1e-12)
    np.testing.assert_allclose(X_6C.rotation().col(2), [0, 0, 1], atol=1e-12)
    for q in _random_q(np.random.default_rng(1), 5):
        plant.SetPositions(ctx, instance, q)
        X_WC = cam.CalcPoseInWorld(ctx)
        X_W6 = link6.CalcPoseInWorld(ctx)
        T = _fk_reference(q)
        np.testing.assert_allclose(X_WC.rotation().col(2), T[:3, 2], atol=1e-9)
        np.testing.assert_allclose(X_WC.translation(), T[:3, 3] + CAMERA_OFFSET * T[:3, 2],
                                   atol=1e-9)
        # The lens looks away from the wrist: +Z_C points from the wrist centre outward.
        outward = X_W6.translation() - _wrist_centre_closed_form(q)
        assert outward @ X_WC.rotation().col(2) == pytest.approx(D6, abs=1e-9)


def test_masses_and_inertias_valid():
    _, plant, _, parser = _new_plant()
    instances = [AddViper850(plant, parser),
                 AddTarget(plant, parser, X_WO=RigidTransform([1.0, 0, 0.3])),
                 AddFloor(plant, parser)]
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    for instance in instances:
        for i in plant.GetBodyIndices(instance):
            body = plant.get_body(i)
            M = body.CalcSpatialInertiaInBodyFrame(ctx)
            assert M.get_mass() > 0, body.name()
            assert M.IsPhysicallyValid(), body.name()
            assert M.CalcRotationalInertia().CouldBePhysicallyValid(), body.name()
            assert np.all(np.linalg.eigvalsh(M.CalcRotationalInertia().CopyToFullMatrix3()) > 0)
    moving = sum(plant.GetBodyByName(f"link{i}", instances[0]).default_mass()
                 for i in range(1, 7))
    assert 5.0 < moving < 40.0  # the real Viper 850 weighs about 29 kg with its base


def _hue_deg(rgba):
    h, s, v = colorsys.rgb_to_hsv(rgba.r(), rgba.g(), rgba.b())
    return 360.0 * h, s, v


def test_target_plate_disks_at_documented_square():
    _, plant, scene_graph, parser = _new_plant()
    X_WO = RigidTransform(RollPitchYaw(0.3, -0.2, 1.1), [0.8, 0.1, 0.4])
    instance = AddTarget(plant, parser, X_WO=X_WO)
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    body = plant.GetBodyByName("plate", instance)
    np.testing.assert_allclose(
        plant.GetFrameByName("plate", instance).CalcPoseInWorld(ctx).GetAsMatrix4(),
        X_WO.GetAsMatrix4(), atol=1e-12)
    inspector = scene_graph.model_inspector()
    frame_id = plant.GetBodyFrameIdOrThrow(body.index())
    disks = [g for g in inspector.GetGeometries(frame_id, Role.kPerception)
             if "disk" in inspector.GetName(g)]
    disks.sort(key=inspector.GetName)
    assert len(disks) == 4
    hues = []
    for k, (g, (x, y)) in enumerate(zip(disks, SQUARE_O)):
        X_OG = inspector.GetPoseInFrame(g)  # the body frame is O
        np.testing.assert_allclose(X_OG.translation(), [x, y, 0], atol=1e-12)
        np.testing.assert_allclose(X_OG.rotation().col(2), [0, 0, 1], atol=1e-12)
        shape = inspector.GetShape(g)
        assert type(shape).__name__ == "Cylinder"
        assert shape.radius() == pytest.approx(0.02) and shape.length() <= 0.002
        for props in (inspector.GetPerceptionProperties(g),
                      inspector.GetIllustrationProperties(g)):
            rgba = props.GetProperty("phong", "diffuse")
            hue, sat, val = _hue_deg(rgba)
            assert sat > 0.9 and val > 0.9, inspector.GetName(g)
        hue_err = (hue - COLOR_HUES_DEG[k] + 180) % 360 - 180
        assert abs(hue_err) < 5, (inspector.GetName(g), hue)
        hues.append(hue)
    assert min(abs((a - b + 180) % 360 - 180) for i, a in enumerate(hues)
               for b in hues[i + 1:]) > 45  # pairwise distinct hues
    # The plate: light, unsaturated, its front face at z = 0 of O, behind the disks.
    (plate,) = [g for g in inspector.GetGeometries(frame_id, Role.kPerception)
                if "disk" not in inspector.GetName(g)]
    rgba = inspector.GetPerceptionProperties(plate).GetProperty("phong", "diffuse")
    _, sat, val = _hue_deg(rgba)
    assert sat < 0.1 and val > 0.7
    box = inspector.GetShape(plate)
    z_front = inspector.GetPoseInFrame(plate).translation()[2] + box.height() / 2
    assert z_front == pytest.approx(0.0, abs=1e-12)
    assert box.width() == pytest.approx(0.3) and box.depth() == pytest.approx(0.3)
    # Each disk's visible face stands proud of the plate's front face (renders on top).
    for g in disks:
        z_top = inspector.GetPoseInFrame(g).translation()[2] + inspector.GetShape(g).length() / 2
        assert 0 < z_top - z_front < 0.002


def test_floor_top_at_z0():
    _, plant, scene_graph, parser = _new_plant()
    instance = AddFloor(plant, parser)
    plant.Finalize()
    inspector = scene_graph.model_inspector()
    frame_id = plant.GetBodyFrameIdOrThrow(plant.GetBodyByName("floor", instance).index())
    (g,) = inspector.GetGeometries(frame_id, Role.kProximity)
    box = inspector.GetShape(g)
    top = inspector.GetPoseInFrame(g).translation()[2] + box.height() / 2
    assert top == pytest.approx(0.0, abs=1e-12)
    assert box.width() >= 2 and box.depth() >= 2


def test_scene_directives_camera_sees_target():
    _, plant, _, parser = _new_plant()
    parser.AddModelsFromUrl("package://drake_vs/arm_scene.dmd.yaml")
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    arm = plant.GetModelInstanceByName("viper850")
    np.testing.assert_allclose(plant.GetPositions(ctx, arm), VIPER850_Q_READY, atol=1e-12)
    X_WC = plant.GetFrameByName("camera_optical", arm).CalcPoseInWorld(ctx)
    X_WO = plant.GetFrameByName("plate", plant.GetModelInstanceByName("target_plate")
                                ).CalcPoseInWorld(ctx)
    p_CO = X_WC.inverse().multiply(X_WO.translation())
    assert p_CO[2] > 0.3 and np.hypot(p_CO[0], p_CO[1]) < 0.01
    # Z_C opposite Z_O: the camera looks at the plate's front face.
    assert X_WC.rotation().col(2) @ X_WO.rotation().col(2) == pytest.approx(-1, abs=1e-9)


def test_pd_actuated_arm_tracks_constant_target():
    builder, plant, _, parser = _new_plant(time_step=1e-3)
    arm = AddViper850(plant, parser)
    plant.set_gravity_enabled(arm, False)
    for i in plant.GetJointActuatorIndices():  # (not per instance: [] before Finalize)
        plant.get_mutable_joint_actuator(i).set_controller_gains(PdControllerGains(p=200, d=20))
    plant.Finalize()
    q0 = np.array(VIPER850_Q_READY)
    # PD(200, 20) on inertias up to ~1.5 kg·m² leaves ~2 % of a step after 0.5 s.
    q_target = q0 + 0.02 * np.array([1, -1, 1, -1, 1, -1])
    source = builder.AddSystem(ConstantVectorSource(np.concatenate([q_target, np.zeros(6)])))
    builder.Connect(source.get_output_port(), plant.get_desired_state_input_port(arm))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    plant_ctx = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    plant.SetPositions(plant_ctx, arm, q0)
    simulator.AdvanceTo(0.5)
    q = plant.GetPositions(plant_ctx, arm)
    np.testing.assert_allclose(q, q_target, rtol=0, atol=1e-3)
    assert np.all(np.abs(plant.GetVelocities(plant_ctx, arm)) < 0.05)
