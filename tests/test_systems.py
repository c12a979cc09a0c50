"""Layer-3 tests: each Drake system on its own, inputs fixed, outputs evaluated.

Expected values are computed here independently (Taylor-series matrix exponential,
Drake's RigidTransform / AngleAxis math, the eq. 34.12 rows written out, numpy's
pinv and SVD), never copied from the code under test.
"""

import math

import numpy as np
import numpy.testing as npt
import pytest
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import PortDataType
from pydrake.systems.sensors import CameraInfo

from drake_vs.camera_model import PinholeCamera
from drake_vs.control.status import ServoStatus
from drake_vs.systems import (
    FreeFlyingCamera,
    InteractionMatrixEstimator,
    PointProjector,
    PoseFeatures,
    VisualServoController,
)
from reference_math import L_points, expm_taylor, theta_u, twist_matrix

# ------------------------------------------------------------------ helpers


def _twist_exp(twist, dt):
    return expm_taylor(twist_matrix(np.asarray(twist, float) * dt))


def _pose(rpy, p):
    return RigidTransform(RollPitchYaw(rpy), np.asarray(p, float))


def _project(X_CO, p_OP):
    """Independent projection with Drake's RigidTransform: p_C = X_CO p_O."""
    p_C = np.array([X_CO.multiply(np.asarray(p, float)) for p in p_OP])
    return (p_C[:, :2] / p_C[:, 2:3]).ravel(), p_C[:, 2]


def _update_once(system, context):
    """Runs the discrete update events due at the context's time (t = 0)."""
    simulator = Simulator(system, context)
    simulator.Initialize()
    simulator.AdvancePendingEvents()
    return simulator


# ------------------------------------------------------------------ FreeFlyingCamera

PERIOD = 0.04
X_WC0 = _pose([0.3, -0.2, 0.5], [0.1, -0.3, 0.2])
TWIST = np.array([0.12, -0.05, 0.2, 0.4, -0.3, 0.7])


def _camera_context(camera, twist):
    context = camera.CreateDefaultContext()
    camera.GetInputPort("camera_twist").FixValue(context, np.asarray(twist, float))
    return context


def _X_WC(camera, context):
    return camera.GetOutputPort("X_WC").Eval(context).GetAsMatrix4()


def test_camera_ports():
    camera = FreeFlyingCamera(period=PERIOD)
    assert camera.num_input_ports() == 1
    assert camera.GetInputPort("camera_twist").size() == 6
    assert camera.GetInputPort("camera_twist").get_data_type() == PortDataType.kVectorValued
    assert camera.GetOutputPort("applied_camera_twist").size() == 6
    assert (camera.GetOutputPort("applied_camera_twist").get_data_type()
            == PortDataType.kVectorValued)
    assert camera.GetOutputPort("X_WC").get_data_type() == PortDataType.kAbstractValued
    assert sorted(camera.get_output_port(i).get_name()
                  for i in range(camera.num_output_ports())) == [
        "X_WC", "applied_camera_twist"]
    context = _camera_context(camera, np.zeros(6))
    assert isinstance(camera.GetOutputPort("X_WC").Eval(context), RigidTransform)


def test_camera_initial_pose():
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0)
    context = _camera_context(camera, TWIST)
    npt.assert_allclose(_X_WC(camera, context), X_WC0.GetAsMatrix4(), rtol=0, atol=1e-15)


@pytest.mark.parametrize("num_periods", [1, 5, 12])
def test_camera_constant_twist_matches_exponential(num_periods):
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0)
    context = _camera_context(camera, TWIST)
    simulator = Simulator(camera, context)
    simulator.AdvanceTo(num_periods * PERIOD)
    expected = X_WC0.GetAsMatrix4() @ _twist_exp(TWIST, num_periods * PERIOD)
    npt.assert_allclose(_X_WC(camera, context), expected, rtol=0, atol=1e-12)
    # Processing the update at t_N changes the state, not the pose.
    simulator.AdvancePendingEvents()
    npt.assert_allclose(_X_WC(camera, context), expected, rtol=0, atol=1e-12)


def test_camera_every_sample_matches_exponential():
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0)
    context = _camera_context(camera, TWIST)
    simulator = Simulator(camera, context)
    simulator.Initialize()
    for k in range(1, 8):
        simulator.AdvanceTo(k * PERIOD)
        simulator.AdvancePendingEvents()
        npt.assert_allclose(
            _X_WC(camera, context),
            X_WC0.GetAsMatrix4() @ _twist_exp(TWIST, k * PERIOD), rtol=0, atol=1e-12)


def test_camera_pure_translation_closed_form():
    v = np.array([0.3, -0.2, 0.5])
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0)
    context = _camera_context(camera, np.concatenate([v, np.zeros(3)]))
    Simulator(camera, context).AdvanceTo(10 * PERIOD)
    X = camera.GetOutputPort("X_WC").Eval(context)
    # Body-frame velocity: p_WC = p0 + R_WC0 v t, R unchanged.
    npt.assert_allclose(X.translation(),
                        X_WC0.translation() + X_WC0.rotation().multiply(v * 10 * PERIOD),
                        rtol=0, atol=1e-13)
    npt.assert_allclose(X.rotation().matrix(), X_WC0.rotation().matrix(), rtol=0, atol=1e-14)


def test_camera_pure_rotation_about_z_closed_form():
    wz = 0.9
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0)
    context = _camera_context(camera, [0, 0, 0, 0, 0, wz])
    Simulator(camera, context).AdvanceTo(9 * PERIOD)
    X = camera.GetOutputPort("X_WC").Eval(context)
    expected = X_WC0.multiply(RigidTransform(RotationMatrix.MakeZRotation(wz * 9 * PERIOD)))
    npt.assert_allclose(X.GetAsMatrix4(), expected.GetAsMatrix4(), rtol=0, atol=1e-13)


def test_camera_piecewise_constant_twists_compose():
    twists = [TWIST, np.array([-0.3, 0.1, 0.0, 0.0, 0.5, -0.2]),
              np.array([0.0, 0.0, 0.4, -0.6, 0.0, 0.1])]
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0)
    context = camera.CreateDefaultContext()
    port = camera.GetInputPort("camera_twist")
    simulator = Simulator(camera, context)
    expected = X_WC0.GetAsMatrix4()
    for k, twist in enumerate(twists):
        port.FixValue(context, twist)  # Held from t_k, after the update at t_k.
        simulator.AdvanceTo((k + 1) * PERIOD)
        simulator.AdvancePendingEvents()
        expected = expected @ _twist_exp(twist, PERIOD)
        npt.assert_allclose(_X_WC(camera, context), expected, rtol=0, atol=1e-12)


def test_camera_pose_between_samples_depends_on_time():
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0)
    context = _camera_context(camera, TWIST)
    simulator = Simulator(camera, context)
    k = 3
    simulator.AdvanceTo(k * PERIOD)
    simulator.AdvancePendingEvents()
    X_k = _X_WC(camera, context)
    npt.assert_allclose(X_k, X_WC0.GetAsMatrix4() @ _twist_exp(TWIST, k * PERIOD), rtol=0, atol=1e-12)
    context.SetTime(k * PERIOD + PERIOD / 2)
    X_mid = _X_WC(camera, context)
    npt.assert_allclose(X_mid, X_k @ _twist_exp(TWIST, PERIOD / 2), rtol=0, atol=1e-12)
    assert np.max(np.abs(X_mid - X_k)) > 1e-3
    # The simulator gives the same pose mid-period.
    context.SetTime(k * PERIOD)
    simulator.AdvanceTo(k * PERIOD + 0.25 * PERIOD)
    npt.assert_allclose(_X_WC(camera, context),
                        X_k @ _twist_exp(TWIST, 0.25 * PERIOD), rtol=0, atol=1e-12)


@pytest.mark.parametrize("bad", [
    [np.nan, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, np.inf], [0.1, 0.2, -np.inf, 0, 0, 0.3],
    [np.nan] * 6])
def test_camera_non_finite_command_gives_zero_twist(bad):
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0, max_linear_speed=1.0)
    context = _camera_context(camera, bad)
    applied = camera.GetOutputPort("applied_camera_twist").Eval(context)
    npt.assert_array_equal(applied, np.zeros(6))
    simulator = Simulator(camera, context)
    simulator.AdvanceTo(5.5 * PERIOD)
    X = _X_WC(camera, context)
    assert np.all(np.isfinite(X))
    npt.assert_allclose(X, X_WC0.GetAsMatrix4(), rtol=0, atol=1e-15)


def test_camera_applied_twist_unchanged_without_limits():
    camera = FreeFlyingCamera(period=PERIOD)
    context = _camera_context(camera, TWIST * 100.0)
    npt.assert_allclose(camera.GetOutputPort("applied_camera_twist").Eval(context),
                        TWIST * 100.0, rtol=0, atol=0)


@pytest.mark.parametrize("command, max_v, max_w, active", [
    ([1.0, -2.0, 2.0, 0.1, 0.2, -0.2], 0.5, 10.0, "linear"),   # ‖v‖ = 3
    ([0.01, 0.0, 0.02, 3.0, 0.0, -4.0], 1.0, 1.0, "angular"),  # ‖ω‖ = 5
    ([3.0, 0.0, 4.0, 0.0, 6.0, 8.0], 1.0, 1.0, "angular"),     # 5 vs 10: ω wins
])
def test_camera_speed_limits_scale_uniformly(command, max_v, max_w, active):
    command = np.array(command)
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0,
                              max_linear_speed=max_v, max_angular_speed=max_w)
    context = _camera_context(camera, command)
    applied = camera.GetOutputPort("applied_camera_twist").Eval(context)
    lin, ang = np.linalg.norm(applied[:3]), np.linalg.norm(applied[3:])
    assert lin <= max_v * (1 + 1e-12) and ang <= max_w * (1 + 1e-12)
    if active == "linear":
        npt.assert_allclose(lin, max_v, rtol=1e-12)
    else:
        npt.assert_allclose(ang, max_w, rtol=1e-12)
    # Direction kept: applied = α · command with one α in (0, 1).
    alpha = (applied @ command) / (command @ command)
    assert 0.0 < alpha < 1.0
    npt.assert_allclose(applied, alpha * command, rtol=0, atol=1e-14)
    # And the camera moves with the applied twist.
    Simulator(camera, context).AdvanceTo(3 * PERIOD)
    npt.assert_allclose(_X_WC(camera, context),
                        X_WC0.GetAsMatrix4() @ _twist_exp(applied, 3 * PERIOD), rtol=0, atol=1e-12)


def test_camera_speed_limit_inactive_below_limit():
    camera = FreeFlyingCamera(period=PERIOD, max_linear_speed=10.0, max_angular_speed=10.0)
    context = _camera_context(camera, TWIST)
    npt.assert_allclose(camera.GetOutputPort("applied_camera_twist").Eval(context),
                        TWIST, rtol=1e-15)


@pytest.mark.parametrize("period", [0.0, -1.0, math.nan, math.inf])
def test_camera_bad_period(period):
    with pytest.raises(ValueError, match="period"):
        FreeFlyingCamera(period=period)


@pytest.mark.parametrize("name", ["max_linear_speed", "max_angular_speed"])
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan])
def test_camera_bad_speed_limit(name, value):
    with pytest.raises(ValueError, match=name):
        FreeFlyingCamera(period=PERIOD, **{name: value})


# ------------------------------------------------------------------ PointProjector

P_OP = np.array([[-0.1, -0.1, 0.0], [0.1, -0.1, 0.02], [0.1, 0.1, -0.03], [-0.1, 0.1, 0.0],
                 [0.0, 0.05, 0.1]])
X_WO_DEFAULT = _pose([0.1, 0.2, -0.3], [0.05, 0.1, 1.2])
X_WC_PROJ = _pose([-0.05, 0.1, 0.2], [0.02, -0.04, 0.1])


def _projector_context(projector, X_WC, X_WO=None):
    context = projector.CreateDefaultContext()
    projector.GetInputPort("X_WC").FixValue(context, X_WC)
    if X_WO is not None:
        projector.GetInputPort("X_WO").FixValue(context, X_WO)
    return context


def _eval(system, context, name):
    return system.GetOutputPort(name).Eval(context)


def test_projector_ports():
    projector = PointProjector(p_OP=P_OP)
    n = len(P_OP)
    assert projector.GetInputPort("X_WC").get_data_type() == PortDataType.kAbstractValued
    assert projector.GetInputPort("X_WO").get_data_type() == PortDataType.kAbstractValued
    assert projector.GetOutputPort("features").size() == 2 * n
    assert projector.GetOutputPort("depths").size() == n
    assert projector.GetOutputPort("visibility").size() == n
    assert projector.GetOutputPort("X_CO").get_data_type() == PortDataType.kAbstractValued


def test_projector_default_target_pose():
    projector = PointProjector(p_OP=P_OP, X_WO=X_WO_DEFAULT)
    context = _projector_context(projector, X_WC_PROJ)
    X_CO = X_WC_PROJ.inverse().multiply(X_WO_DEFAULT)
    s, Z = _project(X_CO, P_OP)
    assert np.all(Z > 0)
    npt.assert_allclose(_eval(projector, context, "features"), s, rtol=0, atol=1e-14)
    npt.assert_allclose(_eval(projector, context, "depths"), Z, rtol=0, atol=1e-14)
    npt.assert_array_equal(_eval(projector, context, "visibility"), np.ones(len(P_OP)))
    npt.assert_allclose(_eval(projector, context, "X_CO").GetAsMatrix4(),
                        X_CO.GetAsMatrix4(), rtol=0, atol=1e-14)


def test_projector_uses_connected_target_pose():
    projector = PointProjector(p_OP=P_OP, X_WO=X_WO_DEFAULT)
    X_WO = _pose([-0.2, 0.05, 0.4], [-0.1, 0.08, 0.9])
    context = _projector_context(projector, X_WC_PROJ, X_WO)
    X_CO = X_WC_PROJ.inverse().multiply(X_WO)
    s, Z = _project(X_CO, P_OP)
    s_default, _ = _project(X_WC_PROJ.inverse().multiply(X_WO_DEFAULT), P_OP)
    assert np.max(np.abs(s - s_default)) > 1e-2  # The test can tell them apart.
    npt.assert_allclose(_eval(projector, context, "features"), s, rtol=0, atol=1e-14)
    npt.assert_allclose(_eval(projector, context, "depths"), Z, rtol=0, atol=1e-14)
    npt.assert_allclose(_eval(projector, context, "X_CO").GetAsMatrix4(),
                        X_CO.GetAsMatrix4(), rtol=0, atol=1e-14)


def test_projector_identity_default_target_pose():
    p_OP = np.array([[0.1, -0.2, 1.0], [0.3, 0.1, 2.0]])
    projector = PointProjector(p_OP=p_OP)
    context = _projector_context(projector, RigidTransform())
    npt.assert_allclose(_eval(projector, context, "features"), [0.1, -0.2, 0.15, 0.05],
                        rtol=0, atol=1e-15)
    npt.assert_allclose(_eval(projector, context, "depths"), [1.0, 2.0], rtol=0, atol=1e-15)


def test_projector_visibility_with_camera():
    camera = PinholeCamera.FromFovY(640, 480, 60)
    info = CameraInfo(640, 480, math.radians(60))
    # Points given directly in C (X_WO = X_WC = identity).
    p_OP = np.array([
        [0.1, -0.05, 1.0],   # inside
        [0.0, 0.0, -1.0],    # behind the camera
        [1.0, 0.0, 1.0],     # right of the image: u = c_u + f_x > 640
        [0.0, -0.9, 1.0],    # above the image: v < 0
        [-0.3, 0.2, 2.0],    # inside
        [0.2, 0.1, 0.0],     # in the camera plane (Z = 0)
    ])
    projector = PointProjector(p_OP=p_OP, camera=camera)
    context = _projector_context(projector, RigidTransform())
    u = info.center_x() + info.focal_x() * p_OP[:, 0] / np.where(p_OP[:, 2] > 0, p_OP[:, 2], 1)
    v = info.center_y() + info.focal_y() * p_OP[:, 1] / np.where(p_OP[:, 2] > 0, p_OP[:, 2], 1)
    inside = ((p_OP[:, 2] > 0) & (u >= -0.5) & (u <= 639.5) & (v >= -0.5) & (v <= 479.5))
    npt.assert_array_equal(inside, [True, False, False, False, True, False])
    npt.assert_array_equal(_eval(projector, context, "visibility"), inside.astype(float))
    s = _eval(projector, context, "features")
    assert np.all(np.isfinite(s))
    npt.assert_array_equal(s[2:4], [0.0, 0.0])  # Documented: zeros behind the camera.
    npt.assert_array_equal(s[10:12], [0.0, 0.0])
    npt.assert_allclose(s[[0, 1, 4, 5]], [0.1, -0.05, 1.0, 0.0], rtol=0, atol=1e-15)
    npt.assert_allclose(_eval(projector, context, "depths"), p_OP[:, 2], rtol=0, atol=1e-15)


def test_projector_without_camera_visibility_is_depth_sign():
    p_OP = np.array([[5.0, 0.0, 1.0], [0.0, 0.0, -2.0]])  # far outside any image
    projector = PointProjector(p_OP=p_OP)
    context = _projector_context(projector, RigidTransform())
    npt.assert_array_equal(_eval(projector, context, "visibility"), [1.0, 0.0])
    s = _eval(projector, context, "features")
    assert np.all(np.isfinite(s))
    npt.assert_allclose(s[:2], [5.0, 0.0], rtol=0, atol=1e-15)


def test_projector_point_behind_after_camera_moves():
    # The camera is put past the target, looking away: every point is behind.
    projector = PointProjector(p_OP=P_OP, X_WO=X_WO_DEFAULT,
                               camera=PinholeCamera.FromFovY(640, 480, 60))
    X_WC = RigidTransform(X_WO_DEFAULT.translation() + [0.0, 0.0, 0.5])
    context = _projector_context(projector, X_WC)
    _, Z = _project(X_WC.inverse().multiply(X_WO_DEFAULT), P_OP)
    assert np.all(Z < 0)
    npt.assert_allclose(_eval(projector, context, "depths"), Z, rtol=0, atol=1e-14)
    npt.assert_array_equal(_eval(projector, context, "visibility"), np.zeros(len(P_OP)))
    assert np.all(np.isfinite(_eval(projector, context, "features")))


@pytest.mark.parametrize("p_OP", [
    np.zeros((4, 2)), np.zeros((0, 3)), np.zeros(3),
    [[0.0, 0.0, 1.0], [np.nan, 0.0, 1.0]], [[0.0, np.inf, 1.0]]])
def test_projector_bad_points(p_OP):
    with pytest.raises(ValueError, match="p_OP"):
        PointProjector(p_OP=p_OP)


# ------------------------------------------------------------ InteractionMatrixEstimator

S_STAR = np.array([-0.13, -0.13, 0.13, -0.13, 0.13, 0.13, -0.13, 0.13])
Z_STAR = np.array([0.75, 0.75, 0.75, 0.75])
S_CUR = np.array([0.05, -0.2, 0.21, -0.08, 0.12, 0.09, -0.04, 0.02])
Z_CUR = np.array([1.0, 1.1, 0.95, 0.9])


def _estimator_context(estimator, s, Z):
    context = estimator.CreateDefaultContext()
    estimator.GetInputPort("features").FixValue(context, np.asarray(s, float))
    estimator.GetInputPort("depths").FixValue(context, np.asarray(Z, float))
    return context


def _expected_L(mode):
    if mode == "current":
        return L_points(S_CUR, Z_CUR)
    if mode == "desired":
        return L_points(S_STAR, Z_STAR)
    return 0.5 * (L_points(S_CUR, Z_CUR) + L_points(S_STAR, Z_STAR))


def test_estimator_ports():
    estimator = InteractionMatrixEstimator(
        mode="current", desired_features=S_STAR, desired_depths=Z_STAR)
    assert estimator.GetInputPort("features").size() == 8
    assert estimator.GetInputPort("depths").size() == 4
    assert estimator.GetOutputPort("interaction_matrix").size() == 48
    assert estimator.GetOutputPort("interaction_matrix_pinv").size() == 48
    assert estimator.GetOutputPort("condition_number").size() == 1
    assert estimator.GetOutputPort("rank").size() == 1


@pytest.mark.parametrize("mode", ["current", "desired", "mean"])
def test_estimator_modes(mode):
    estimator = InteractionMatrixEstimator(
        mode=mode, desired_features=S_STAR, desired_depths=Z_STAR)
    context = _estimator_context(estimator, S_CUR, Z_CUR)
    L_expected = _expected_L(mode)
    L = _eval(estimator, context, "interaction_matrix").reshape(8, 6)
    npt.assert_allclose(L, L_expected, rtol=1e-14, atol=1e-14)
    L_pinv = _eval(estimator, context, "interaction_matrix_pinv").reshape(6, 8)
    npt.assert_allclose(L_pinv, np.linalg.pinv(L_expected), rtol=1e-9, atol=1e-11)
    sv = np.linalg.svd(L_expected, compute_uv=False)
    npt.assert_allclose(_eval(estimator, context, "condition_number")[0],
                        sv.max() / sv.min(), rtol=1e-10)
    npt.assert_array_equal(_eval(estimator, context, "rank"), [6.0])


def test_estimator_modes_differ():
    # Otherwise the parametrised test above could not tell the modes apart.
    Ls = [_expected_L(m) for m in ("current", "desired", "mean")]
    assert min(np.abs(Ls[0] - Ls[1]).max(), np.abs(Ls[1] - Ls[2]).max(),
               np.abs(Ls[0] - Ls[2]).max()) > 1e-2


def test_estimator_desired_mode_ignores_inputs():
    estimator = InteractionMatrixEstimator(
        mode="desired", desired_features=S_STAR, desired_depths=Z_STAR)
    context = _estimator_context(estimator, S_CUR * 3, Z_CUR * 2)
    npt.assert_allclose(_eval(estimator, context, "interaction_matrix").reshape(8, 6),
                        L_points(S_STAR, Z_STAR), rtol=1e-14, atol=1e-14)


def test_estimator_one_point():
    s_star, Z_star = np.array([0.1, -0.2]), np.array([0.8])
    estimator = InteractionMatrixEstimator(
        mode="current", desired_features=s_star, desired_depths=Z_star)
    context = _estimator_context(estimator, [0.3, 0.05], [1.5])
    L = L_points([0.3, 0.05], [1.5])
    npt.assert_allclose(_eval(estimator, context, "interaction_matrix").reshape(2, 6), L,
                        rtol=0, atol=1e-15)
    npt.assert_allclose(_eval(estimator, context, "interaction_matrix_pinv").reshape(6, 2),
                        np.linalg.pinv(L), rtol=1e-10, atol=1e-12)
    sv = np.linalg.svd(L, compute_uv=False)
    npt.assert_allclose(_eval(estimator, context, "condition_number")[0],
                        sv[0] / sv[1], rtol=1e-10)


def test_estimator_rank_deficient():
    # Four copies of one point: L̂ has rank 2, so σ_min = 0 and cond = inf; the
    # pseudo-inverse drops the zero singular values.
    s = np.tile([0.1, -0.05], 4)
    Z = np.full(4, 0.9)
    estimator = InteractionMatrixEstimator(
        mode="current", desired_features=S_STAR, desired_depths=Z_STAR)
    context = _estimator_context(estimator, s, Z)
    L = L_points(s, Z)
    assert np.linalg.matrix_rank(L) == 2
    assert _eval(estimator, context, "condition_number")[0] == math.inf
    npt.assert_array_equal(_eval(estimator, context, "rank"), [2.0])
    npt.assert_allclose(_eval(estimator, context, "interaction_matrix_pinv").reshape(6, 8),
                        np.linalg.pinv(L, rcond=1e-6), rtol=1e-9, atol=1e-11)


@pytest.mark.parametrize("mode", ["current", "mean"])
@pytest.mark.parametrize("Z, s", [
    ([1.0, 0.0, 0.9, 1.0], S_CUR),
    ([1.0, 1.0, -0.5, 1.0], S_CUR),
    ([1.0, np.nan, 0.9, 1.0], S_CUR),
    (Z_CUR, np.where(np.arange(8) == 3, np.nan, S_CUR)),
    (Z_CUR, np.where(np.arange(8) == 0, np.inf, S_CUR)),
])
def test_estimator_degenerate_inputs(mode, Z, s):
    estimator = InteractionMatrixEstimator(
        mode=mode, desired_features=S_STAR, desired_depths=Z_STAR)
    context = _estimator_context(estimator, s, Z)
    assert _eval(estimator, context, "condition_number")[0] == math.inf
    for name in ("interaction_matrix", "interaction_matrix_pinv"):
        value = _eval(estimator, context, name)
        assert np.all(np.isfinite(value))
        npt.assert_array_equal(value, np.zeros(48))


def test_estimator_unknown_mode():
    with pytest.raises(ValueError, match="mode"):
        InteractionMatrixEstimator(
            mode="median", desired_features=S_STAR, desired_depths=Z_STAR)


@pytest.mark.parametrize("s_star, Z_star", [
    (S_STAR, Z_STAR[:3]), (S_STAR[:6], Z_STAR), (S_STAR[:7], Z_STAR[:3])])
def test_estimator_mismatched_desired_sizes(s_star, Z_star):
    with pytest.raises(ValueError):
        InteractionMatrixEstimator(mode="current", desired_features=s_star,
                                   desired_depths=Z_star)


# ------------------------------------------------------------------ PoseFeatures

X_CO_CASES = [
    _pose([0.17, -0.17, 0.87], [0.15, -0.1, 1.0]),
    _pose([0.4, 0.3, -0.2], [-0.05, 0.2, 0.6]),
    RigidTransform(RotationMatrix(AngleAxis(math.radians(175.0),
                                            np.array([0.3, -0.4, 0.8]) / math.sqrt(0.89))),
                   [0.0, 0.02, 0.8]),
    RigidTransform([0.01, -0.02, 0.7]),
    RigidTransform(RotationMatrix(AngleAxis(1e-7, np.array([0.0, 0.6, 0.8]))),
                   [0.0, 0.0, 0.75]),
]
X_CDO_CASES = [RigidTransform([0.0, 0.0, 0.75]), _pose([0.1, -0.2, 0.3], [0.03, 0.01, 0.7])]


def _pose_context(system, X_CO):
    context = system.CreateDefaultContext()
    system.GetInputPort("X_CO").FixValue(context, X_CO)
    return context


def _expected_pose_features(feature, X_CO, X_CdO):
    X_CdC = X_CdO.multiply(X_CO.inverse())
    tu = theta_u(X_CdC.rotation().matrix())
    if feature == "cto":
        return np.concatenate([X_CO.translation(), tu]), np.concatenate(
            [X_CdO.translation(), np.zeros(3)])
    return np.concatenate([X_CdC.translation(), tu]), np.zeros(6)


def test_pose_features_ports():
    system = PoseFeatures(feature="cto", X_CdO=X_CDO_CASES[0])
    assert system.GetInputPort("X_CO").get_data_type() == PortDataType.kAbstractValued
    for name, size in (("features", 6), ("desired_features", 6), ("interaction_matrix", 36),
                       ("interaction_matrix_pinv", 36), ("condition_number", 1)):
        assert system.GetOutputPort(name).size() == size


@pytest.mark.parametrize("feature", ["cto", "cstar_tc"])
@pytest.mark.parametrize("i_co", range(len(X_CO_CASES)))
@pytest.mark.parametrize("i_cdo", range(len(X_CDO_CASES)))
def test_pose_features_definitions(feature, i_co, i_cdo):
    X_CO, X_CdO = X_CO_CASES[i_co], X_CDO_CASES[i_cdo]
    system = PoseFeatures(feature=feature, X_CdO=X_CdO)
    context = _pose_context(system, X_CO)
    s, s_star = _expected_pose_features(feature, X_CO, X_CdO)
    npt.assert_allclose(_eval(system, context, "features"), s, rtol=0, atol=1e-12)
    npt.assert_allclose(_eval(system, context, "desired_features"), s_star, rtol=0, atol=1e-15)
    L = _eval(system, context, "interaction_matrix").reshape(6, 6)
    npt.assert_allclose(_eval(system, context, "interaction_matrix_pinv").reshape(6, 6),
                        np.linalg.pinv(L), rtol=1e-9, atol=1e-11)
    sv = np.linalg.svd(L, compute_uv=False)
    npt.assert_allclose(_eval(system, context, "condition_number")[0], sv[0] / sv[-1],
                        rtol=1e-9)


@pytest.mark.parametrize("feature", ["cto", "cstar_tc"])
@pytest.mark.parametrize("i_co", [0, 1])
def test_pose_features_interaction_matrix_is_the_derivative(feature, i_co):
    """ds/dt = L v_c when the camera moves with the body twist v_c = (v, ω):
    X_C'O = exp(dt v̂_c)⁻¹ X_CO. Central differences of the system's own s."""
    X_CO, X_CdO = X_CO_CASES[i_co], X_CDO_CASES[1]
    system = PoseFeatures(feature=feature, X_CdO=X_CdO)
    context = _pose_context(system, X_CO)
    L = _eval(system, context, "interaction_matrix").reshape(6, 6)
    h = 1e-6
    L_fd = np.zeros((6, 6))
    for j in range(6):
        e = np.zeros(6)
        e[j] = 1.0
        s_of = []
        for dt in (h, -h):
            X_CC2 = _twist_exp(e, dt)
            X_C2O = RigidTransform(np.linalg.inv(X_CC2) @ X_CO.GetAsMatrix4())
            system.GetInputPort("X_CO").FixValue(context, X_C2O)
            s_of.append(_eval(system, context, "features").copy())
        L_fd[:, j] = (s_of[0] - s_of[1]) / (2 * h)
    npt.assert_allclose(L, L_fd, rtol=0, atol=1e-7)


def test_pose_features_unknown_feature():
    with pytest.raises(ValueError, match="feature"):
        PoseFeatures(feature="ctc", X_CdO=X_CDO_CASES[0])


def test_features_from_pose_wraps_any_feature_function():
    from drake_vs.features.feature_set import FeatureSet
    from drake_vs.features.points import point_interaction_matrix, project_points
    from drake_vs.systems import FeaturesFromPose

    p_OP = np.array([[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0]])
    s_star = np.array([0.1, 0.0, 0.0, 0.1, -0.1, 0.0])

    def points(X_CO):
        s, Z = project_points(X_CO, p_OP)
        return FeatureSet(s=s, s_star=s_star, L=point_interaction_matrix(s, Z))

    system = FeaturesFromPose(feature_function=points, num_features=6)
    X_CO = X_CO_CASES[1]
    context = _pose_context(system, X_CO)
    s, Z = project_points(X_CO.GetAsMatrix4(), p_OP)
    L = point_interaction_matrix(s, Z)
    npt.assert_allclose(system.GetOutputPort("features").Eval(context), s, atol=1e-15)
    npt.assert_array_equal(system.GetOutputPort("desired_features").Eval(context), s_star)
    npt.assert_allclose(system.GetOutputPort("interaction_matrix").Eval(context),
                        L.ravel(), atol=1e-15)
    npt.assert_allclose(
        system.GetOutputPort("interaction_matrix_pinv").Eval(context).reshape(6, 6),
        np.linalg.inv(L), rtol=1e-9, atol=1e-9)
    with pytest.raises(ValueError, match="num_features"):
        FeaturesFromPose(feature_function=points, num_features=0)
    with pytest.raises(TypeError, match="callable"):
        FeaturesFromPose(feature_function=None, num_features=6)


# ------------------------------------------------------------ VisualServoController

K = 4
S = np.array([0.3, -0.2, 0.1, 0.4])
S_DES = np.array([0.1, 0.1, -0.1, 0.2])
L_PINV = np.arange(6 * K, dtype=float).reshape(6, K) / 10.0 - 1.0
GAIN = 0.7


def _controller(**kwargs):
    args = dict(num_features=K, gain=GAIN, period=PERIOD)
    args.update(kwargs)
    return VisualServoController(**args)


def _controller_context(controller, s=S, s_star=S_DES, L_pinv=L_PINV, visibility=None,
                        cond=None):
    context = controller.CreateDefaultContext()
    controller.GetInputPort("features").FixValue(context, np.asarray(s, float))
    controller.GetInputPort("desired_features").FixValue(context, np.asarray(s_star, float))
    controller.GetInputPort("interaction_matrix_pinv").FixValue(
        context, np.asarray(L_pinv, float).ravel())  # row-major 6×k
    if visibility is not None:
        controller.GetInputPort("visibility").FixValue(context, np.asarray(visibility, float))
    if cond is not None:
        controller.GetInputPort("condition_number").FixValue(context, [float(cond)])
    return context


def _outputs(controller, context):
    return (controller.GetOutputPort("camera_twist").Eval(context).copy(),
            controller.GetOutputPort("error").Eval(context).copy(),
            ServoStatus(int(controller.GetOutputPort("status").Eval(context)[0])))


def _expected_twist(gain=GAIN, s=S, s_star=S_DES, L_pinv=L_PINV):
    e = np.asarray(s) - np.asarray(s_star)
    return -gain * (np.asarray(L_pinv) @ e), e


def test_controller_ports():
    controller = _controller(num_visibility_flags=3)
    for name, size in (("features", K), ("desired_features", K),
                       ("interaction_matrix_pinv", 6 * K), ("visibility", 3),
                       ("condition_number", 1)):
        assert controller.GetInputPort(name).size() == size
    for name, size in (("camera_twist", 6), ("error", K), ("status", 1)):
        assert controller.GetOutputPort(name).size() == size
    assert not _controller().HasInputPort("visibility")


def test_controller_law():
    controller = _controller()
    context = _controller_context(controller)
    _update_once(controller, context)
    twist, error, status = _outputs(controller, context)
    v_expected, e_expected = _expected_twist()
    npt.assert_allclose(error, e_expected, rtol=0, atol=1e-15)
    npt.assert_allclose(twist, v_expected, rtol=1e-14, atol=1e-15)
    assert np.abs(v_expected).max() > 0.1
    assert status == ServoStatus.OK


def test_controller_feedforward_port():
    controller = _controller()
    assert controller.GetInputPort("error_time_derivative").size() == K
    context = _controller_context(controller)
    de_dt = np.array([0.05, -0.1, 0.2, 0.0])
    controller.GetInputPort("error_time_derivative").FixValue(context, de_dt)
    _update_once(controller, context)
    twist, _, status = _outputs(controller, context)
    v_expected, _ = _expected_twist()
    npt.assert_allclose(twist, v_expected - L_PINV @ de_dt, rtol=1e-14, atol=1e-15)
    assert status == ServoStatus.OK


def test_controller_reports_no_convergence_before_its_start_time():
    # A planned s*(t) starts at s(0): e = 0 there is not convergence.
    for start, expected in ((0.0, ServoStatus.CONVERGED), (1.0, ServoStatus.OK)):
        controller = _controller(convergence_threshold=1e-6, convergence_start_time=start)
        context = _controller_context(controller, s_star=S)
        _update_once(controller, context)
        assert _outputs(controller, context)[2] == expected
    with pytest.raises(ValueError, match="convergence_start_time"):
        _controller(convergence_start_time=-1.0)


def test_controller_row_major_pinv():
    # A non-symmetric 6×k layout: a column-major read would give another twist.
    L_pinv = np.zeros((6, K))
    L_pinv[0, 1] = 1.0  # vx = −λ e_1
    L_pinv[5, 3] = 2.0  # wz = −2 λ e_3
    controller = _controller()
    context = _controller_context(controller, L_pinv=L_pinv)
    _update_once(controller, context)
    twist, _, _ = _outputs(controller, context)
    e = S - S_DES
    npt.assert_allclose(twist, [-GAIN * e[1], 0, 0, 0, 0, -2 * GAIN * e[3]], rtol=0, atol=1e-15)


def test_controller_outputs_are_state_before_first_update():
    controller = _controller(num_visibility_flags=K)
    context = _controller_context(controller, visibility=np.ones(K), cond=10.0)
    twist, error, status = _outputs(controller, context)
    npt.assert_array_equal(twist, np.zeros(6))
    npt.assert_array_equal(error, np.zeros(K))
    assert status == ServoStatus.OK
    for i in range(controller.num_input_ports()):
        for o in range(controller.num_output_ports()):
            assert not controller.HasDirectFeedthrough(i, o), (i, o)
    assert not controller.HasAnyDirectFeedthrough()


def test_controller_holds_its_output_until_the_next_sample():
    controller = _controller()
    context = _controller_context(controller)
    simulator = _update_once(controller, context)
    v0, _, _ = _outputs(controller, context)
    s_new = S + np.array([0.1, -0.05, 0.02, 0.0])
    controller.GetInputPort("features").FixValue(context, s_new)
    simulator.AdvanceTo(0.5 * PERIOD)
    npt.assert_allclose(_outputs(controller, context)[0], v0, rtol=0, atol=0)
    simulator.AdvanceTo(PERIOD)
    simulator.AdvancePendingEvents()
    v1, e1, _ = _outputs(controller, context)
    v_expected, e_expected = _expected_twist(s=s_new)
    npt.assert_allclose(v1, v_expected, rtol=1e-14, atol=1e-15)
    npt.assert_allclose(e1, e_expected, rtol=0, atol=1e-15)


def test_controller_converged():
    s = S_DES + np.array([1e-4, -2e-4, 0.0, 1e-4])
    controller = _controller(convergence_threshold=1e-3)
    context = _controller_context(controller, s=s)
    _update_once(controller, context)
    twist, error, status = _outputs(controller, context)
    assert np.linalg.norm(s - S_DES) < 1e-3
    assert status == ServoStatus.CONVERGED
    npt.assert_allclose(twist, _expected_twist(s=s)[0], rtol=1e-12, atol=1e-17)
    # Just above the threshold: not converged.
    controller = _controller(convergence_threshold=0.5 * np.linalg.norm(s - S_DES))
    context = _controller_context(controller, s=s)
    _update_once(controller, context)
    assert _outputs(controller, context)[2] == ServoStatus.OK


@pytest.mark.parametrize("visibility", [[1, 1, 0, 1], [0, 0, 0, 0], [1, 0, 1, 1]])
def test_controller_features_lost_on_visibility(visibility):
    controller = _controller(num_visibility_flags=4)
    context = _controller_context(controller, visibility=visibility)
    _update_once(controller, context)
    twist, error, status = _outputs(controller, context)
    assert status == ServoStatus.FEATURES_LOST
    npt.assert_array_equal(twist, np.zeros(6))
    assert np.all(np.isfinite(error))


def test_controller_all_visible_is_ok():
    controller = _controller(num_visibility_flags=4)
    context = _controller_context(controller, visibility=np.ones(4))
    _update_once(controller, context)
    twist, _, status = _outputs(controller, context)
    assert status == ServoStatus.OK
    npt.assert_allclose(twist, _expected_twist()[0], rtol=1e-14, atol=1e-15)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_controller_features_lost_on_non_finite_features(bad):
    s = S.copy()
    s[2] = bad
    controller = _controller(num_visibility_flags=4)
    context = _controller_context(controller, s=s, visibility=np.ones(4))
    _update_once(controller, context)
    twist, error, status = _outputs(controller, context)
    assert status == ServoStatus.FEATURES_LOST
    npt.assert_array_equal(twist, np.zeros(6))
    assert np.all(np.isfinite(error))
    # The finite entries of e are still reported.
    npt.assert_allclose(error[[0, 1, 3]], (S - S_DES)[[0, 1, 3]], rtol=0, atol=1e-15)


def test_controller_singular_condition_number():
    controller = _controller()
    context = _controller_context(controller, cond=np.inf)
    _update_once(controller, context)
    twist, error, status = _outputs(controller, context)
    assert status == ServoStatus.SINGULAR
    assert np.all(np.isfinite(twist))
    npt.assert_allclose(twist, _expected_twist()[0], rtol=1e-14, atol=1e-15)
    # A moderate condition number is fine.
    context = _controller_context(controller, cond=50.0)
    _update_once(controller, context)
    assert _outputs(controller, context)[2] == ServoStatus.OK


def test_controller_singular_nan_condition_number():
    controller = _controller()
    context = _controller_context(controller, cond=np.nan)
    _update_once(controller, context)
    twist, _, status = _outputs(controller, context)
    assert status == ServoStatus.SINGULAR
    npt.assert_allclose(twist, _expected_twist()[0], rtol=1e-14, atol=1e-15)


def test_controller_optional_inputs_unconnected():
    controller = _controller(num_visibility_flags=K)
    context = _controller_context(controller)  # visibility, condition_number not fixed
    _update_once(controller, context)
    twist, error, status = _outputs(controller, context)
    assert status == ServoStatus.OK
    npt.assert_allclose(twist, _expected_twist()[0], rtol=1e-14, atol=1e-15)


def test_controller_singular_nan_pinv():
    L_pinv = L_PINV.copy()
    L_pinv[2, 1] = np.nan
    controller = _controller()
    context = _controller_context(controller, L_pinv=L_pinv)
    _update_once(controller, context)
    twist, error, status = _outputs(controller, context)
    assert status == ServoStatus.SINGULAR
    npt.assert_array_equal(twist, np.zeros(6))
    assert np.all(np.isfinite(error))


def test_controller_set_gain():
    controller = _controller()
    context = _controller_context(controller)
    controller.set_gain(context, 2.5)
    _update_once(controller, context)
    npt.assert_allclose(_outputs(controller, context)[0], _expected_twist(gain=2.5)[0],
                        rtol=1e-14, atol=1e-15)
    # Another context keeps the constructor's gain.
    other = _controller_context(controller)
    _update_once(controller, other)
    npt.assert_allclose(_outputs(controller, other)[0], _expected_twist()[0],
                        rtol=1e-14, atol=1e-15)
    with pytest.raises(ValueError):
        controller.set_gain(context, 0.0)
    with pytest.raises(ValueError):
        controller.set_gain(context, -1.0)


@pytest.mark.parametrize("kwargs, word", [
    (dict(gain=0.0), "gain"), (dict(gain=-1.0), "gain"), (dict(gain=math.nan), "gain"),
    (dict(period=0.0), "period"), (dict(period=-0.04), "period"),
    (dict(period=math.nan), "period"),
    (dict(num_features=0), "num_features"), (dict(num_features=-2), "num_features")])
def test_controller_bad_arguments(kwargs, word):
    with pytest.raises(ValueError, match=word):
        _controller(**kwargs)
