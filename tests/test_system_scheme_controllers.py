"""PartitionedController, SwitchingController and FeatureTrajectorySource: each
system applies its layer-2 law, and handles lost or degenerate input."""

import math

import numpy as np
import numpy.testing as npt
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.analysis import Simulator

from drake_vs.control import (
    ServoLaw,
    SwitchingState,
    ServoStatus,
    partitioned_velocity,
    plan_feature_trajectory,
    switching_step,
)
from drake_vs.control.law import AdaptiveGain
from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.systems import (
    FeatureTrajectorySource,
    PartitionedController,
    SwitchingController,
)

SQUARE = np.array([[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]])
X_CdO = RigidTransform([0.0, 0.0, 0.75])
X_CO = RigidTransform(RollPitchYaw(0.1, -0.05, 2.6), [0.03, -0.02, 0.9])
S_STAR, Z_STAR = project_points(X_CdO.GetAsMatrix4(), SQUARE)
S, Z = project_points(X_CO.GetAsMatrix4(), SQUARE)


def _step(system, context):
    simulator = Simulator(system, context)
    simulator.Initialize()
    simulator.AdvancePendingEvents()
    return (system.GetOutputPort("camera_twist").Eval(context).copy(),
            ServoStatus(int(system.GetOutputPort("status").Eval(context)[0])))


def _context(system, s=S, depths=Z, visibility=None):
    context = system.CreateDefaultContext()
    system.GetInputPort("features").FixValue(context, s)
    system.GetInputPort("depths").FixValue(context, depths)
    if visibility is not None:
        system.GetInputPort("visibility").FixValue(context, visibility)
    if system.HasInputPort("X_CO"):
        system.GetInputPort("X_CO").FixValue(context, X_CO)
    return context


def _partitioned():
    return PartitionedController(desired_features=S_STAR, gain=0.5, gain_vz=0.3,
                                 gain_wz=0.7, period=0.04)


def test_partitioned_controller_applies_the_partitioned_law():
    system = _partitioned()
    v, status = _step(system, _context(system))
    expected = partitioned_velocity(S, S_STAR, point_interaction_matrix(S, Z), gain=0.5,
                                    gain_vz=0.3, gain_wz=0.7).camera_twist
    npt.assert_allclose(v, expected, atol=1e-14)
    assert status == ServoStatus.OK and np.abs(v).max() > 0.01


def test_partitioned_controller_stops_on_lost_or_degenerate_points():
    system = _partitioned()
    v, status = _step(system, _context(system, visibility=[1, 1, 0, 1]))
    assert status == ServoStatus.FEATURES_LOST and not v.any()
    v, status = _step(system, _context(system, depths=[0.8, -0.1, 0.8, 0.8]))
    assert status == ServoStatus.FEATURES_LOST and not v.any()
    collapsed = np.tile(S[:2], 4)  # All four points on one spot: σ = 0.
    v, status = _step(system, _context(system, s=collapsed))
    assert status == ServoStatus.SINGULAR and not v.any()
    with pytest.raises(ValueError, match="3 points"):
        PartitionedController(desired_features=S_STAR[:4], gain=0.5, gain_vz=0.3,
                              gain_wz=0.7, period=0.04)


def test_switching_controller_follows_switching_step():
    system = SwitchingController(desired_features=S_STAR, desired_depths=Z_STAR,
                                 X_CdO=X_CdO, gain=0.5, gamma_I=1.0, gamma_P=0.5,
                                 period=0.04)
    context = _context(system)
    v, status = _step(system, context)
    expected, state = switching_step(
        SwitchingState(), s=S, s_star=S_STAR, L_ibvs=point_interaction_matrix(S, Z),
        X_CO=X_CO.GetAsMatrix4(), X_CdO=X_CdO.GetAsMatrix4(), gain=0.5, gamma_I=1.0,
        gamma_P=0.5)
    # ½θ² ≈ 3.4 > γ_P: PBVS from the first step.
    assert state.law == ServoLaw.PBVS
    npt.assert_allclose(v, expected, atol=1e-14)
    assert system.GetOutputPort("active_law").Eval(context)[0] == float(ServoLaw.PBVS)
    assert status == ServoStatus.OK


def test_trajectory_source_outputs_the_plan_and_its_feed_forward():
    plan = plan_feature_trajectory(S, S_STAR, 2.0)
    source = FeatureTrajectorySource(trajectory=plan)
    context = source.CreateDefaultContext()
    for t in (0.0, 0.7, 2.0, 3.0):
        context.SetTime(t)
        s_star, s_star_dot = plan.evaluate(t)
        npt.assert_allclose(source.GetOutputPort("desired_features").Eval(context),
                            s_star, atol=1e-15)
        npt.assert_allclose(source.GetOutputPort("error_time_derivative").Eval(context),
                            -s_star_dot, atol=1e-15)
    context.SetTime(0.0)
    npt.assert_allclose(source.GetOutputPort("desired_features").Eval(context), S)
    context.SetTime(1.0)  # Half-way, min-jerk: the midpoint at top speed.
    npt.assert_allclose(source.GetOutputPort("desired_features").Eval(context),
                        0.5 * (S + S_STAR), atol=1e-12)
    speed = source.GetOutputPort("desired_feature_velocity").Eval(context)
    npt.assert_allclose(speed, 1.875 * (S_STAR - S) / 2.0, atol=1e-12)
    with pytest.raises(TypeError):
        FeatureTrajectorySource(trajectory=None)


def _switching(**kwargs):
    arguments = dict(desired_features=S_STAR, desired_depths=Z_STAR, X_CdO=X_CdO,
                     gain=0.5, gamma_I=1e-3, gamma_P=1e-3, period=0.04)
    arguments.update(kwargs)
    return SwitchingController(**arguments)


def _partitioned_with(**kwargs):
    arguments = dict(desired_features=S_STAR, gain=0.5, gain_vz=0.3, gain_wz=0.7,
                     period=0.04)
    arguments.update(kwargs)
    return PartitionedController(**arguments)


@pytest.mark.parametrize("make, kwargs, word", [
    (_partitioned_with, dict(period=0.0), "PartitionedController period"),
    (_partitioned_with, dict(period=math.inf), "PartitionedController period"),
    (_partitioned_with, dict(gain_vz=-0.3), "gain_vz"),
    (_partitioned_with, dict(gain_wz=math.nan), "gain_wz"),
    (_partitioned_with, dict(convergence_threshold=-1.0), "convergence_threshold"),
    (_switching, dict(period=-0.04), "SwitchingController period"),
    (_switching, dict(gain=0.0), "gain"),
    (_switching, dict(gamma_I=math.inf), "gamma_I"),
    (_switching, dict(gamma_P=True), "gamma_P"),
])
def test_bad_arguments_are_refused_by_name(make, kwargs, word):
    with pytest.raises(ValueError, match=rf"^{word}: "):
        make(**kwargs)


def _gain_output(system, context):
    return system.GetOutputPort("gain").Eval(context)[0]


def test_partitioned_controller_takes_an_adaptive_gain_and_reports_it():
    adaptive = AdaptiveGain(4.0, 0.4, 30.0)
    system = PartitionedController(desired_features=S_STAR, gain=adaptive, gain_vz=0.3,
                                   gain_wz=0.7, period=0.04)
    context = _context(system)
    assert _gain_output(system, context) == pytest.approx(4.0)  # λ(e = 0)
    v, status = _step(system, context)
    expected = partitioned_velocity(S, S_STAR, point_interaction_matrix(S, Z),
                                    gain=adaptive, gain_vz=0.3, gain_wz=0.7)
    npt.assert_allclose(v, expected.camera_twist, atol=1e-14)
    assert _gain_output(system, context) == expected.gain == adaptive(S - S_STAR)
    constant = _partitioned()
    context = _context(constant)
    _step(constant, context)
    assert _gain_output(constant, context) == 0.5


def test_switching_controller_reports_the_gain_of_the_active_law():
    adaptive = AdaptiveGain(4.0, 0.4, 30.0)
    system = SwitchingController(desired_features=S_STAR, desired_depths=Z_STAR,
                                 X_CdO=X_CdO, gain=adaptive, gamma_I=1.0, gamma_P=0.5,
                                 period=0.04)
    context = _context(system)
    v, _ = _step(system, context)
    expected, state = switching_step(
        SwitchingState(), s=S, s_star=S_STAR, L_ibvs=point_interaction_matrix(S, Z),
        X_CO=X_CO.GetAsMatrix4(), X_CdO=X_CdO.GetAsMatrix4(), gain=adaptive,
        gamma_I=1.0, gamma_P=0.5)
    assert state.law == ServoLaw.PBVS  # λ at ‖e_P‖∞, not at the image error
    npt.assert_allclose(v, expected, atol=1e-14)
    assert _gain_output(system, context) == state.gain != adaptive(S - S_STAR)
