"""Layer-3 tests of JointSpaceMapper on small arms built here in code (no URDF).

The references are independent of the code under test: finite differences of the
camera pose X_WC(q) from Drake's forward kinematics, the joint axes themselves,
Drake's Jacobian with its halves swapped by hand, and numpy's pinv.
"""

import numpy as np
import numpy.testing as npt
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    JacobianWrtVariable,
    RevoluteJoint,
    SpatialInertia,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, Integrator

from drake_vs.control.status import ServoStatus
from drake_vs.systems.joint_space_mapper import JointSpaceMapper
from fixtures_reference_math import expm_taylor, twist_matrix

X_EC = RigidTransform(RollPitchYaw(0.3, -0.5, 1.1), [0.04, -0.02, 0.09])


def _make_arm(joints, *, position_limits=None, velocity_limits=None):
    """A serial arm: joints = [(X_PJ, axis)], each joint's parent frame at X_PJ in
    the previous link; a 1-dof distractor instance comes first, so the arm's
    velocity columns do not start at 0. Returns plant, arm instance, camera frame,
    joints."""
    plant = MultibodyPlant(0.0)
    inertia = SpatialInertia.SolidSphereWithMass(1.0, 0.05)
    other = plant.AddModelInstance("other")
    other_body = plant.AddRigidBody("other_link", other, inertia)
    plant.AddJoint(RevoluteJoint("other_joint", plant.world_frame(),
                                 other_body.body_frame(), [1.0, 0.0, 0.0]))
    arm = plant.AddModelInstance("arm")
    parent = plant.world_frame()
    arm_joints = []
    for i, (X_PJ, axis) in enumerate(joints):
        body = plant.AddRigidBody(f"link{i}", arm, inertia)
        F = plant.AddFrame(FixedOffsetFrame(f"joint{i}_parent", parent, X_PJ))
        if position_limits is None:
            joint = RevoluteJoint(f"joint{i}", F, body.body_frame(), axis)
        else:
            lo, hi = position_limits[i]
            joint = RevoluteJoint(f"joint{i}", F, body.body_frame(), axis, lo, hi)
        joint = plant.AddJoint(joint)
        if velocity_limits is not None:
            joint.set_velocity_limits([-velocity_limits[i]], [velocity_limits[i]])
        arm_joints.append(joint)
        parent = body.body_frame()
    camera = plant.AddFrame(FixedOffsetFrame("camera_optical", parent, X_EC))
    plant.Finalize()
    return plant, arm, camera, arm_joints


def _six_dof(**kwargs):
    rng = np.random.default_rng(6)
    base = [[0, 0, 1], [0, 1, 0], [0, 1, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0]]
    offsets = [[0, 0, 0.3], [0.05, 0, 0.2], [0, 0, 0.45], [0.1, 0, 0.05],
               [0.3, 0, 0], [0.08, 0, 0]]
    joints = [(RigidTransform(RollPitchYaw(0.1 * rng.standard_normal(3)), p),
               np.asarray(a, float) + 0.15 * rng.standard_normal(3))
              for a, p in zip(base, offsets)]
    return _make_arm(joints, **kwargs)


def _seven_dof(**kwargs):
    rng = np.random.default_rng(8)
    base = [[0, 0, 1], [0, 1, 0], [0, 0, 1], [0, -1, 0], [0, 0, 1], [0, 1, 0],
            [0, 0, 1]]
    offsets = [[0, 0, 0.3], [0, 0, 0.05], [0, 0, 0.35], [0.02, 0, 0.05],
               [0, 0, 0.35], [0, 0.01, 0.05], [0, 0, 0.1]]
    joints = [(RigidTransform(p), np.asarray(a, float) + 0.1 * rng.standard_normal(3))
              for a, p in zip(base, offsets)]
    return _make_arm(joints, **kwargs)


def _planar_three_dof():
    joints = [(RigidTransform([0.0, 0.0, 0.2]), [0, 0, 1.0])] + [
        (RigidTransform([0.4, 0.0, 0.0]), [0, 0, 1.0]) for _ in range(2)]
    return _make_arm(joints)


Q6 = np.array([0.3, -0.6, 0.9, 0.4, -0.7, 0.5])
Q7 = np.array([0.2, 0.5, 0.3, -1.0, 0.3, 0.8, 0.4])


def _X_WC(plant, context, arm, camera, q):
    plant.SetPositions(context, arm, q)
    return plant.CalcRelativeTransform(context, plant.world_frame(), camera).GetAsMatrix4()


def _reference_jacobian(plant, arm, camera, joints, q):
    """Drake's J_WC_C, columns picked by velocity_start(), halves swapped by hand."""
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, arm, q)
    J = plant.CalcJacobianSpatialVelocity(
        context, JacobianWrtVariable.kV, camera, np.zeros(3), plant.world_frame(), camera)
    J = J[:, [j.velocity_start() for j in joints]]
    return np.vstack([J[3:], J[:3]])


def _evaluate(mapper, q, **inputs):
    context = mapper.CreateDefaultContext()
    mapper.GetInputPort("position").FixValue(context, q)
    for name, value in inputs.items():
        mapper.GetInputPort(name).FixValue(context, value)
    qdot = mapper.GetOutputPort("velocity_command").Eval(context)
    sigma = mapper.GetOutputPort("manipulability").Eval(context)[0]
    return qdot, sigma


# ------------------------------------------------------------------ the Jacobian


@pytest.mark.parametrize("make, q", [(_six_dof, Q6), (_seven_dof, Q7)])
def test_camera_jacobian_against_finite_differences_of_the_pose(make, q):
    plant, arm, camera, joints = make()
    mapper = JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm)
    npt.assert_array_equal(mapper.velocity_indices, [j.velocity_start() for j in joints])
    assert 0 not in mapper.velocity_indices  # The distractor instance holds column 0.
    J = mapper.CalcCameraJacobian(q)
    assert J.shape == (6, len(q))
    context = plant.CreateDefaultContext()
    X0_inv = np.linalg.inv(_X_WC(plant, context, arm, camera, q))
    h = 1e-5
    for i in range(len(q)):
        e = np.zeros(len(q))
        e[i] = h
        # X0⁻¹ X(q ± h e_i) = exp(±h ξ̂ + O(h²)): the central difference is ξ̂.
        xi_hat = (X0_inv @ _X_WC(plant, context, arm, camera, q + e)
                  - X0_inv @ _X_WC(plant, context, arm, camera, q - e)) / (2 * h)
        v = xi_hat[:3, 3]
        w = np.array([xi_hat[2, 1], xi_hat[0, 2], xi_hat[1, 0]])
        npt.assert_allclose(J[:3, i], v, atol=1e-6, err_msg=f"linear, joint {i}")
        npt.assert_allclose(J[3:, i], w, atol=1e-6, err_msg=f"angular, joint {i}")
    npt.assert_allclose(J, _reference_jacobian(plant, arm, camera, joints, q), atol=1e-14)


def test_jacobian_ordering_angular_part_is_the_joint_axis_in_the_camera_frame():
    plant, arm, camera, joints = _six_dof()
    mapper = JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm)
    J = mapper.CalcCameraJacobian(Q6)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, arm, Q6)
    # Joint 0's axis, in world (its parent frame is fixed in the world).
    axis_F = joints[0].revolute_axis()
    R_WF = joints[0].frame_on_parent().CalcPoseInWorld(context).rotation().matrix()
    p_WF = joints[0].frame_on_parent().CalcPoseInWorld(context).translation()
    X_WC = _X_WC(plant, context, arm, camera, Q6)
    R_CW = X_WC[:3, :3].T
    axis_W = R_WF @ axis_F
    npt.assert_allclose(J[3:, 0], R_CW @ axis_W, atol=1e-12)
    # And the linear part: the velocity of C's origin, ω × (p_WC − p_axis), in C.
    npt.assert_allclose(J[:3, 0], R_CW @ np.cross(axis_W, X_WC[:3, 3] - p_WF), atol=1e-12)


# ------------------------------------------------------------------ the mapping


def test_output_reproduces_the_twist_on_a_six_dof_arm():
    plant, arm, camera, joints = _six_dof()
    mapper = JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm,
                              damping=0.05, singular_threshold=0.02)
    v_c = np.array([0.05, -0.02, 0.03, 0.1, -0.2, 0.15])
    qdot, sigma = _evaluate(mapper, Q6, camera_twist=v_c)
    J = _reference_jacobian(plant, arm, camera, joints, Q6)
    assert sigma == pytest.approx(np.linalg.svd(J, compute_uv=False)[-1], rel=1e-12)
    assert sigma > 0.02  # Regular pose: the adaptive damping is off.
    npt.assert_allclose(J @ qdot, v_c, atol=1e-12)
    npt.assert_allclose(qdot, np.linalg.solve(J, v_c), atol=1e-12)


def test_singular_pose_output_stays_bounded():
    plant, arm, camera, joints = _planar_three_dof()
    stretched = np.zeros(3)
    near = np.array([0.0, 1e-4, 0.0])
    # Along the stretched arm (its x axis in world), expressed in C: unreachable.
    context = plant.CreateDefaultContext()
    R_CW = _X_WC(plant, context, arm, camera, stretched)[:3, :3].T
    v_c = np.concatenate([R_CW @ [0.1, 0.05, 0.0], R_CW @ [0.0, 0.0, 0.1]])
    mu = 0.05
    damped = JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm,
                              damping=mu, singular_threshold=0.05)
    plain = JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm)
    for q in (stretched, near):
        qdot, sigma = _evaluate(damped, q, camera_twist=v_c)
        assert np.all(np.isfinite(qdot))
        assert np.linalg.norm(qdot) <= np.linalg.norm(v_c) / (2 * mu) * (1 + 1e-9)
        assert sigma < 1e-3
    qdot_plain, _ = _evaluate(plain, near, camera_twist=v_c)
    assert np.linalg.norm(qdot_plain) > 1e3  # Undamped: blows up near the singularity.
    qdot_stretched, sigma = _evaluate(plain, stretched, camera_twist=v_c)
    assert np.all(np.isfinite(qdot_stretched)) and sigma < 1e-12


def test_velocity_limits_scale_uniformly():
    limits = np.array([0.5, 0.4, 0.3, 0.6, 0.7, 0.8])
    plant, arm, camera, joints = _six_dof(velocity_limits=limits)
    v_c = np.array([0.3, -0.2, 0.4, 0.6, -0.5, 0.9])
    free = JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm,
                            velocity_lower_limits=np.full(6, -np.inf),
                            velocity_upper_limits=np.full(6, np.inf))
    limited = JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm)
    qdot_free, _ = _evaluate(free, Q6, camera_twist=v_c)
    qdot, _ = _evaluate(limited, Q6, camera_twist=v_c)  # The plant's limits.
    ratio = np.abs(qdot_free) / limits
    assert ratio.max() > 1.0  # The command does need scaling.
    npt.assert_allclose(qdot, qdot_free / ratio.max(), atol=1e-12)  # Direction kept.
    assert np.max(np.abs(qdot) / limits) == pytest.approx(1.0, abs=1e-12)
    # Explicit limits override the plant's.
    tight = JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm,
                             velocity_lower_limits=-0.5 * limits,
                             velocity_upper_limits=0.5 * limits)
    qdot_tight, _ = _evaluate(tight, Q6, camera_twist=v_c)
    npt.assert_allclose(qdot_tight, 0.5 * qdot, atol=1e-12)


def test_joint_limit_task_on_a_redundant_arm_keeps_the_twist():
    limits = [(-2.5, 2.5)] * 6 + [(-0.5, 0.5)]
    plant, arm, camera, joints = _seven_dof(position_limits=limits)
    q = Q7.copy()
    q[6] = 0.45  # Near its upper limit.
    v_c = np.array([0.05, -0.02, 0.03, 0.1, -0.2, 0.15])
    min_norm = JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm)
    avoiding = JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm,
                                joint_limit_gain=2.0)
    qdot_min, _ = _evaluate(min_norm, q, camera_twist=v_c)
    qdot, _ = _evaluate(avoiding, q, camera_twist=v_c)
    J = _reference_jacobian(plant, arm, camera, joints, q)
    npt.assert_allclose(J @ qdot_min, v_c, atol=1e-12)
    npt.assert_allclose(qdot_min, np.linalg.pinv(J) @ v_c, atol=1e-12)
    npt.assert_allclose(J @ qdot, v_c, atol=1e-9)
    assert np.linalg.norm(qdot - qdot_min) > 1e-2
    # The null-space motion points away from the limit of joint 6.
    _, _, Vt = np.linalg.svd(J)
    n = Vt[-1]
    assert (qdot - qdot_min)[6] < 0.0
    npt.assert_allclose(qdot - qdot_min, n * (n @ (qdot - qdot_min)), atol=1e-12)


def _scale_and_limited(mapper, q, v_c):
    context = mapper.CreateDefaultContext()
    mapper.GetInputPort("position").FixValue(context, q)
    mapper.GetInputPort("camera_twist").FixValue(context, v_c)
    return (mapper.GetOutputPort("command_scale").Eval(context)[0],
            mapper.GetOutputPort("limited_joint").Eval(context)[0])


@pytest.mark.parametrize("offset_deg, sign, scale_below_one, limited", [
    (0.3, 1.0, True, 3),     # Within 1° of the limit, moving into it: blocked.
    (0.3, -1.0, False, 0),   # Within 1°, moving away: not clipped.
    (2.0, 1.0, True, 0),     # Clipped by the approach bound, but 2° away.
])
def test_command_scale_and_limited_joint(offset_deg, sign, scale_below_one, limited):
    upper, tau = 1.0, 0.1
    limits = [(-2.5, 2.5)] * 2 + [(-upper, upper)] + [(-2.5, 2.5)] * 3
    plant, arm, camera, joints = _six_dof(position_limits=limits)
    q = Q6.copy()
    q[2] = upper - np.radians(offset_deg)
    qdot_wanted = np.array([0.01, -0.02, sign * 1.0, 0.02, 0.01, -0.01])
    J = _reference_jacobian(plant, arm, camera, joints, q)
    mapper = JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm,
                              velocity_lower_limits=np.full(6, -np.inf),
                              velocity_upper_limits=np.full(6, np.inf),
                              position_limit_time_constant=tau)
    scale, joint = _scale_and_limited(mapper, q, J @ qdot_wanted)
    # Joint 3's bound (distance to its limit)/τ is the only one that binds.
    expected = min(1.0, (upper - q[2]) / tau / qdot_wanted[2]) if sign > 0 else 1.0
    assert (expected < 1.0) == scale_below_one
    assert scale == pytest.approx(expected, rel=1e-9)
    assert joint == limited
    qdot, _ = _evaluate(mapper, q, camera_twist=J @ qdot_wanted)
    npt.assert_allclose(qdot, expected * qdot_wanted, atol=1e-9)


def test_explicit_position_limits_override_the_plant_s():
    plant, arm, camera, joints = _six_dof(position_limits=[(-2.5, 2.5)] * 6)
    q = Q6.copy()
    upper = np.full(6, 2.5)
    upper[2] = q[2]  # Joint 3 at the given limit: no motion into it at all.
    mapper = JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm,
                              position_upper_limits=upper,
                              position_lower_limits=np.full(6, -2.5))
    J = _reference_jacobian(plant, arm, camera, joints, q)
    scale, joint = _scale_and_limited(mapper, q, J @ np.array([0, 0, 0.5, 0, 0, 0.0]))
    assert scale == 0.0 and joint == 3
    scale, joint = _scale_and_limited(mapper, q, J @ np.array([0, 0, -0.5, 0, 0, 0.0]))
    assert scale == pytest.approx(1.0, abs=1e-12) and joint == 0
    with pytest.raises(ValueError, match="^position_lower_limits, position_upper_limits"):
        JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm,
                         position_upper_limits=np.full(5, 1.0))


def test_non_finite_inputs_give_zero_output():
    plant, arm, camera, joints = _six_dof()
    mapper = JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm,
                              joint_limit_gain=0.0)
    qdot, sigma = _evaluate(mapper, Q6, camera_twist=[np.nan, 0, 0, 0, 0, 0])
    assert np.array_equal(qdot, np.zeros(6)) and sigma > 0.0
    qdot, sigma = _evaluate(mapper, np.full(6, np.nan), camera_twist=np.ones(6))
    assert np.array_equal(qdot, np.zeros(6)) and sigma == 0.0
    assert _scale_and_limited(mapper, np.full(6, np.nan), np.ones(6)) == (0.0, 0.0)


def test_direct_mode():
    plant, arm, camera, joints = _six_dof()
    k = 8
    rng = np.random.default_rng(9)
    L = rng.standard_normal((k, 6))
    e = rng.standard_normal(k)
    mapper = JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm,
                              mode="direct", num_features=k, gain=0.8)
    assert mapper.HasInputPort("error") and not mapper.HasInputPort("camera_twist")
    context = mapper.CreateDefaultContext()
    mapper.GetInputPort("position").FixValue(context, Q6)
    mapper.GetInputPort("error").FixValue(context, e)
    mapper.GetInputPort("interaction_matrix").FixValue(context, L.ravel())
    J = _reference_jacobian(plant, arm, camera, joints, Q6)
    qdot = mapper.GetOutputPort("velocity_command").Eval(context)
    npt.assert_allclose(qdot, -0.8 * np.linalg.pinv(L @ J) @ e, atol=1e-12)
    mapper.set_gain(context, 1.6)
    npt.assert_allclose(mapper.GetOutputPort("velocity_command").Eval(context),
                        2 * qdot, atol=1e-12)
    with pytest.raises(ValueError):
        JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm,
                         mode="direct", gain=1.0)
    with pytest.raises(ValueError):
        JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm,
                         mode="sideways")


def _direct_mapper(k, gain):
    plant, arm, camera, joints = _six_dof()
    mapper = JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm,
                              mode="direct", num_features=k, gain=gain)
    return mapper, _reference_jacobian(plant, arm, camera, joints, Q6)


@pytest.mark.parametrize("k", [8, 6, 2])
def test_direct_mode_with_the_error_time_derivative(k):
    """q̇ = −Ĵ_s⁺ (λ e + ∂ê/∂t) (34.38 with its ∂e/∂t term), Ĵ_s = L̂ J, against
    numpy's pinv; for k ≤ 6 (full row rank) Ĵ_s q̇ = −(λ e + ∂ê/∂t) exactly: the
    feed-forward cancels the target's motion in the features, and for k = 2 (a
    centroid on 6 joints) q̇ is the minimum-norm solution."""
    rng = np.random.default_rng(10 + k)
    L, e, de_dt = rng.standard_normal((k, 6)), rng.standard_normal(k), rng.standard_normal(k)
    mapper, J = _direct_mapper(k, 0.7)
    assert mapper.HasInputPort("error_time_derivative")
    qdot, _ = _evaluate(mapper, Q6, error=e, interaction_matrix=L.ravel(),
                        error_time_derivative=de_dt)
    J_s = L @ J
    npt.assert_allclose(qdot, -np.linalg.pinv(J_s) @ (0.7 * e + de_dt), atol=1e-11)
    if k <= 6:
        npt.assert_allclose(J_s @ qdot, -(0.7 * e + de_dt), atol=1e-10)
    if k == 2:  # Minimum norm: q̇ in the row space of Ĵ_s.
        coefficients = np.linalg.lstsq(J_s.T, qdot, rcond=None)[0]
        npt.assert_allclose(J_s.T @ coefficients, qdot, atol=1e-11)
    # The law's two terms add: only ∂ê/∂t with e = 0, and linear in both.
    only_rate, _ = _evaluate(mapper, Q6, error=np.zeros(k), interaction_matrix=L.ravel(),
                             error_time_derivative=de_dt)
    only_error, _ = _evaluate(mapper, Q6, error=e, interaction_matrix=L.ravel(),
                              error_time_derivative=np.zeros(k))
    npt.assert_allclose(only_rate, -np.linalg.pinv(J_s) @ de_dt, atol=1e-11)
    npt.assert_allclose(only_rate + only_error, qdot, atol=1e-11)


def test_direct_mode_without_the_error_time_derivative_and_with_a_bad_one():
    """Left unconnected, ∂ê/∂t is 0 (34.38 without the term); a non-finite one
    commands nothing."""
    rng = np.random.default_rng(21)
    L, e = rng.standard_normal((2, 6)), rng.standard_normal(2)
    mapper, J = _direct_mapper(2, 1.3)
    unconnected, _ = _evaluate(mapper, Q6, error=e, interaction_matrix=L.ravel())
    npt.assert_allclose(unconnected, -1.3 * np.linalg.pinv(L @ J) @ e, atol=1e-11)
    zero, _ = _evaluate(mapper, Q6, error=e, interaction_matrix=L.ravel(),
                        error_time_derivative=np.zeros(2))
    npt.assert_allclose(zero, unconnected, atol=1e-14)
    bad, _ = _evaluate(mapper, Q6, error=e, interaction_matrix=L.ravel(),
                       error_time_derivative=[np.nan, 0.0])
    assert np.array_equal(bad, np.zeros(6))
    # A twist-mode mapper has no such input.
    plant, arm, camera, _ = _six_dof()
    assert not JointSpaceMapper(plant=plant, camera_frame=camera,
                                model_instance=arm).HasInputPort("error_time_derivative")


def test_direct_mode_commands_nothing_when_the_law_lost_its_features():
    """The law's e is stale on a FEATURES_LOST sample (its own twist is zero):
    the direct law then holds q̇ = 0; any other status leaves it as it is."""
    rng = np.random.default_rng(22)
    L, e = rng.standard_normal((8, 6)), rng.standard_normal(8)
    mapper, J = _direct_mapper(8, 1.0)
    lost, _ = _evaluate(mapper, Q6, error=e, interaction_matrix=L.ravel(),
                        law_status=[float(ServoStatus.FEATURES_LOST)])
    assert np.array_equal(lost, np.zeros(6))
    for status in (ServoStatus.OK, ServoStatus.SINGULAR):
        qdot, _ = _evaluate(mapper, Q6, error=e, interaction_matrix=L.ravel(),
                            law_status=[float(status)])
        npt.assert_allclose(qdot, -np.linalg.pinv(L @ J) @ e, atol=1e-11)


def test_set_gain_in_a_larger_diagram():
    """set_gain takes the mapper's own context, here a subcontext of the root."""
    plant, arm, camera, _ = _six_dof()
    k = 8
    rng = np.random.default_rng(10)
    L = rng.standard_normal((k, 6))
    builder = DiagramBuilder()
    mapper = builder.AddSystem(JointSpaceMapper(
        plant=plant, camera_frame=camera, model_instance=arm, mode="direct",
        num_features=k, gain=0.8))
    for name, value in (("position", Q6), ("error", rng.standard_normal(k)),
                        ("interaction_matrix", L.ravel())):
        source = builder.AddSystem(ConstantVectorSource(value))
        builder.Connect(source.get_output_port(), mapper.GetInputPort(name))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    mapper_context = mapper.GetMyMutableContextFromRoot(context)
    qdot = mapper.GetOutputPort("velocity_command").Eval(mapper_context).copy()
    mapper.set_gain(mapper_context, 2.4)
    npt.assert_allclose(mapper.GetOutputPort("velocity_command").Eval(mapper_context),
                        3 * qdot, rtol=1e-12, atol=1e-15)
    twist_mapper = JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm)
    with pytest.raises(RuntimeError, match="mode='direct'"):
        twist_mapper.set_gain(twist_mapper.CreateDefaultContext(), 1.0)


@pytest.mark.parametrize("kwargs, word", [
    (dict(damping=-0.1), "damping"), (dict(damping=np.nan), "damping"),
    (dict(singular_threshold=np.inf), "singular_threshold"),
    (dict(singular_threshold=-1e-3), "singular_threshold"),
    (dict(joint_limit_gain=-1.0), "joint_limit_gain"),
    (dict(joint_limit_gain=np.nan), "joint_limit_gain"),
    (dict(position_limit_time_constant=0.0), "position_limit_time_constant"),
    (dict(position_limit_time_constant=np.inf), "position_limit_time_constant"),
    (dict(mode="sideways"), "mode"),
    (dict(near_limit_angle=-0.1), "near_limit_angle"),
    (dict(near_limit_angle=np.nan), "near_limit_angle"),
    (dict(mode="direct", num_features=0, gain=1.0), "num_features"),
    (dict(mode="direct", num_features=6.0, gain=1.0), "num_features"),
    (dict(mode="direct", num_features=6, gain=0.0), "gain"),
])
def test_bad_arguments_are_refused_by_name(kwargs, word):
    plant, arm, camera, _ = _six_dof()
    with pytest.raises(ValueError, match=rf"^{word}: "):
        JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm, **kwargs)


def test_closed_loop_with_an_integrator_moves_the_camera_by_the_twist():
    plant, arm, camera, joints = _six_dof()
    v_c = np.array([0.02, -0.01, 0.03, 0.05, -0.04, 0.06])
    builder = DiagramBuilder()
    mapper = builder.AddSystem(JointSpaceMapper(
        plant=plant, camera_frame=camera, model_instance=arm))
    integrator = builder.AddSystem(Integrator(6))
    source = builder.AddSystem(ConstantVectorSource(v_c))
    builder.Connect(source.get_output_port(), mapper.GetInputPort("camera_twist"))
    builder.Connect(mapper.GetOutputPort("velocity_command"), integrator.get_input_port())
    builder.Connect(integrator.get_output_port(), mapper.GetInputPort("position"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    integrator.set_integral_value(integrator.GetMyMutableContextFromRoot(context), Q6)
    simulator.get_mutable_integrator().set_target_accuracy(1e-8)
    T = 0.5
    simulator.AdvanceTo(T)
    q_T = integrator.get_output_port().Eval(integrator.GetMyContextFromRoot(context))
    plant_context = plant.CreateDefaultContext()
    X_expected = _X_WC(plant, plant_context, arm, camera, Q6) @ expm_taylor(
        twist_matrix(v_c * T))
    npt.assert_allclose(_X_WC(plant, plant_context, arm, camera, q_T), X_expected,
                        atol=1e-6)


def test_joint_mode_passes_q_dot_through_the_limits_only():
    limits = np.array([0.5, 0.4, 0.3, 0.6, 0.7, 0.8])
    plant, arm, camera, joints = _six_dof(velocity_limits=limits)
    mapper = JointSpaceMapper(plant=plant, camera_frame=camera, model_instance=arm,
                              mode="joint")
    assert mapper.GetInputPort("joint_velocity").size() == 6
    assert not mapper.HasInputPort("camera_twist")
    inside = 0.5 * limits * np.array([1, -1, 1, -1, 1, -1])
    qdot, sigma = _evaluate(mapper, Q6, joint_velocity=inside)
    np.testing.assert_array_equal(qdot, inside)
    J = _reference_jacobian(plant, arm, camera, joints, Q6)
    assert sigma == pytest.approx(np.linalg.svd(J, compute_uv=False)[-1], rel=1e-12)
    qdot, _ = _evaluate(mapper, Q6, joint_velocity=4 * inside)  # Twice the limits.
    np.testing.assert_allclose(qdot, 2 * inside, rtol=1e-12)
    qdot, _ = _evaluate(mapper, Q6, joint_velocity=[np.nan, 0, 0, 0, 0, 0])
    np.testing.assert_array_equal(qdot, np.zeros(6))
