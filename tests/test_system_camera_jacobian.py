"""CameraJacobian's G(q) (v_c = G q̇) for each placement against finite
differences of the Viper 850's kinematics, and the JointSpaceMapper's direct law
and joint-space margins (34.36–34.40) with it."""

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant

from drake_vs.control.eye_to_hand import joint_space_stability_margins
from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.scenes.arm import VIPER850_Q_READY, VIPER850_X_6C, AddViper850
from drake_vs.spatial import homogeneous, inverse_pose, rotation_from_theta_u
from drake_vs.systems import JointSpaceMapper
from drake_vs.systems.camera_jacobian import CameraJacobian, EyeInHand, EyeToHand

Q = np.array(VIPER850_Q_READY) + [0.1, 0.2, -0.15, 0.3, -0.2, 0.4]
# A fixed camera 1 m in front of the flange at Q, looking back at it.
P_N = np.array([[-0.04, -0.04, 0.05], [0.04, -0.04, 0.05], [0.04, 0.04, 0.05],
                [-0.04, 0.04, 0.07]])  # Points on the tool (link6).


@pytest.fixture(scope="module")
def arm():
    plant = MultibodyPlant(0.0)
    instance = AddViper850(plant)
    plant.Finalize()
    return plant, instance


def _X_WN(plant, instance, q):
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, instance, q)
    return plant.GetFrameByName("link6", instance).CalcPoseInWorld(context).GetAsMatrix4()


def _fixed_camera(plant, instance):
    """X_WC: 0.8 m out along the flange's z at Q, looking back at the tool."""
    X_WN = _X_WN(plant, instance, Q)
    eye = X_WN[:3, 3] + 0.8 * X_WN[:3, 2]
    z = X_WN[:3, 3] - eye
    z /= np.linalg.norm(z)
    x = np.cross([0.0, 0.0, 1.0], z)
    x /= np.linalg.norm(x)
    return homogeneous(np.column_stack([x, np.cross(z, x), z]), eye)


def _points_in_camera(plant, instance, q, X_WC):
    X_CN = inverse_pose(X_WC) @ _X_WN(plant, instance, q)
    return (X_CN[:3, :3] @ P_N.T).T + X_CN[:3, 3]


def _check_point_motion(G, positions, qdot, h=1e-6):
    """The points move as a camera with v_c = G q̇ sees fixed points move:
    ṗ = −v − ω × p (34.9)."""
    v = G @ qdot
    p0, p_plus, p_minus = positions(0.0), positions(h), positions(-h)
    rate = (p_plus - p_minus) / (2 * h)
    np.testing.assert_allclose(rate, -v[:3] - np.cross(v[3:], p0), atol=1e-7)


def test_eye_in_hand_G_moves_fixed_points_as_the_camera_does(arm):
    plant, instance = arm
    camera = plant.GetFrameByName("camera_optical", instance)
    G = CameraJacobian(plant, instance, camera, EyeInHand()).Calc(Q)
    p_W = np.array([[0.5, 0.1, 0.0], [0.6, -0.1, 0.02], [0.55, 0.0, 0.05]])
    qdot = np.array([0.3, -0.2, 0.1, 0.4, -0.3, 0.2])

    def positions(t):
        context = plant.CreateDefaultContext()
        plant.SetPositions(context, instance, Q + t * qdot)
        X_CW = inverse_pose(camera.CalcPoseInWorld(context).GetAsMatrix4())
        return (X_CW[:3, :3] @ p_W.T).T + X_CW[:3, 3]

    _check_point_motion(G, positions, qdot)
    # The mount as the law knows it, ᶜX_N ᴺJ (34.35), is the camera frame's own.
    G_mount = CameraJacobian(plant, instance, plant.GetFrameByName("link6", instance),
                             EyeInHand(X_NC=VIPER850_X_6C)).Calc(Q)
    np.testing.assert_allclose(G_mount, G, atol=1e-12)


def test_eye_to_hand_G_both_forms_move_the_tool_points_as_the_camera_sees_them(arm):
    plant, instance = arm
    link6 = plant.GetFrameByName("link6", instance)
    X_WC = _fixed_camera(plant, instance)
    X_CN = inverse_pose(X_WC) @ _X_WN(plant, instance, Q)
    qdot = np.array([-0.2, 0.3, 0.2, -0.4, 0.3, -0.5])
    G_pose = CameraJacobian(plant, instance, link6, EyeToHand()).Calc(Q, X_CN)
    # The world is frame 0 (the arm's base at its origin): ᶜX_0 = X_CW.
    G_base = CameraJacobian(plant, instance, link6,
                            EyeToHand(X_C0=inverse_pose(X_WC))).Calc(Q)
    np.testing.assert_allclose(G_base, G_pose, atol=1e-12)
    _check_point_motion(G_pose, lambda t: _points_in_camera(
        plant, instance, Q + t * qdot, X_WC), qdot)


def test_the_mapper_applies_the_direct_law_with_the_eye_to_hand_G(arm):
    plant, instance = arm
    link6 = plant.GetFrameByName("link6", instance)
    X_WC = _fixed_camera(plant, instance)
    X_CN = inverse_pose(X_WC) @ _X_WN(plant, instance, Q)
    s, Z = project_points(X_CN, P_N)
    L = point_interaction_matrix(s, Z)
    e = np.array([0.01, -0.02, 0.0, 0.01, 0.02, 0.0, -0.01, 0.01])
    mapper = JointSpaceMapper(plant=plant, camera_frame=link6, model_instance=instance,
                              mode="direct", num_features=8, gain=0.7,
                              placement=EyeToHand(), position_limit_time_constant=None,
                              velocity_lower_limits=np.full(6, -100.0),
                              velocity_upper_limits=np.full(6, 100.0))
    context = mapper.CreateDefaultContext()
    mapper.GetInputPort("position").FixValue(context, Q)
    mapper.GetInputPort("error").FixValue(context, e)
    mapper.GetInputPort("interaction_matrix").FixValue(context, L.ravel())
    mapper.GetInputPort("X_CN").FixValue(context, RigidTransform(X_CN))
    qdot = mapper.GetOutputPort("velocity_command").Eval(context)
    J_s = L @ CameraJacobian(plant, instance, link6, EyeToHand()).Calc(Q, X_CN)
    np.testing.assert_allclose(qdot, -0.7 * np.linalg.pinv(J_s) @ e, atol=1e-10)
    # A tool pose not estimated (NaN): nothing commanded, nothing executed.
    mapper.GetInputPort("X_CN").FixValue(context, RigidTransform.MakeUnchecked(
        np.full((3, 4), np.nan)))
    assert np.array_equal(mapper.GetOutputPort("velocity_command").Eval(context),
                          np.zeros(6))
    assert mapper.GetOutputPort("command_scale").Eval(context)[0] == 0.0


@pytest.mark.parametrize("angle_deg", [0.0, 10.0, 60.0, 100.0])
def test_the_margins_of_a_rotated_extrinsic(arm, angle_deg):
    plant, instance = arm
    link6 = plant.GetFrameByName("link6", instance)
    X_WC = _fixed_camera(plant, instance)
    X_C0 = inverse_pose(X_WC)
    # The law's ᶜX_0: the true one turned by the angle about the optical axis
    # (its rotation error), its origin kept.
    turn = homogeneous(rotation_from_theta_u([0.0, 0.0, np.radians(angle_deg)]), [0, 0, 0])
    X_CN = X_C0 @ _X_WN(plant, instance, Q)
    s, Z = project_points(X_CN, P_N)
    L = point_interaction_matrix(s, Z)
    mapper = JointSpaceMapper(plant=plant, camera_frame=link6, model_instance=instance,
                              mode="direct", num_features=8, gain=1.0,
                              placement=EyeToHand(X_C0=turn @ X_C0),
                              true_placement=EyeToHand(X_C0=X_C0))
    context = mapper.CreateDefaultContext()
    for name, value in (("position", Q), ("error", np.zeros(8)),
                        ("interaction_matrix", L.ravel()),
                        ("true_interaction_matrix", L.ravel())):
        mapper.GetInputPort(name).FixValue(context, value)
    margins = mapper.GetOutputPort("joint_margins").Eval(context)
    G = CameraJacobian(plant, instance, link6, EyeToHand(X_C0=X_C0)).Calc(Q)
    G_hat = CameraJacobian(plant, instance, link6, EyeToHand(X_C0=turn @ X_C0)).Calc(Q)
    np.testing.assert_allclose(margins, joint_space_stability_margins(L @ G_hat, L @ G),
                               atol=1e-12)
    if angle_deg == 0.0:
        np.testing.assert_allclose(margins, [1.0, 1.0], atol=1e-9)
    # Ĵ_s⁺ J_s = G_hat⁻¹ G (L of full column rank, G invertible) is similar to
    # the inverse of the turn's 6×6 twist transform: its eigenvalues are 1 and
    # e^(±iθ), real parts ≥ cos θ; local stability is lost past 90°.
    assert margins[1] == pytest.approx(min(1.0, np.cos(np.radians(angle_deg))), abs=1e-9)
    assert (margins[1] > 0) == (angle_deg < 90.0)
    assert margins[0] <= margins[1] + 1e-12
