"""Layer-3 tests of NumericalInteractionEstimator (34.2.9): in small closed loops
with FreeFlyingCamera and PointProjector (the estimator's probe_twist driving the
camera), and with a linear joint-space plant.

The truth is the analytic L of (34.12) at the probing pose (the ViSP tutorial's
start) and numpy's pinv; the probing schedule is checked period by period.
"""

import math

import numpy as np
import numpy.testing as npt
import pytest
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, ConstantVectorSource, LinearSystem, Sine

from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.interaction.numerical import probe_twists
from drake_vs.systems import FreeFlyingCamera, PointProjector, VisualServoController
from drake_vs.systems.numerical_interaction_estimator import NumericalInteractionEstimator
from fixtures_geometry import PERIOD, SQUARE, X_CdO, X_CO_INITIAL, eval_output

S0, Z0 = project_points(X_CO_INITIAL, SQUARE)
L_TRUE = point_interaction_matrix(S0, Z0)
OUTPUTS = ("interaction_matrix_pinv", "condition_number", "rank", "interaction_matrix",
           "probe_twist", "probing")


def _relative(M, truth):
    return np.linalg.norm(M - truth) / np.linalg.norm(truth)


def _camera_loop(estimator, controller=None):
    """Camera ← probe_twist (+ the controller's twist); the estimator sees the
    projected features and the camera's applied twist. The world is the camera's
    start frame, so the target is at ᶜX_o of the tutorial's start."""
    builder = DiagramBuilder()
    camera = builder.AddSystem(FreeFlyingCamera(period=PERIOD))
    projector = builder.AddSystem(PointProjector(p_OP=SQUARE,
                                                 X_WO=RigidTransform(X_CO_INITIAL)))
    builder.AddSystem(estimator)
    builder.Connect(camera.GetOutputPort("X_WC"), projector.GetInputPort("X_WC"))
    builder.Connect(projector.GetOutputPort("features"), estimator.GetInputPort("features"))
    builder.Connect(camera.GetOutputPort("applied_camera_twist"),
                    estimator.GetInputPort("applied_twist"))
    command = estimator.GetOutputPort("probe_twist")
    if controller is not None:
        builder.AddSystem(controller)
        adder = builder.AddSystem(Adder(2, 6))
        desired = builder.AddSystem(ConstantVectorSource(project_points(X_CdO, SQUARE)[0]))
        builder.Connect(projector.GetOutputPort("features"),
                        controller.GetInputPort("features"))
        builder.Connect(desired.get_output_port(), controller.GetInputPort("desired_features"))
        builder.Connect(estimator.GetOutputPort("interaction_matrix_pinv"),
                        controller.GetInputPort("interaction_matrix_pinv"))
        builder.Connect(command, adder.get_input_port(0))
        builder.Connect(controller.GetOutputPort("camera_twist"), adder.get_input_port(1))
        command = adder.get_output_port()
    builder.Connect(command, camera.GetInputPort("camera_twist"))
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    return simulator, camera


def _after_update(simulator, k):
    """Advances to t_k and through the updates there: the state after update k."""
    simulator.AdvanceTo(k * PERIOD)
    simulator.AdvancePendingEvents()


def test_ports_and_probing_length():
    estimator = NumericalInteractionEstimator(period=PERIOD, num_features=8)
    assert estimator.GetInputPort("features").size() == 8
    assert estimator.GetInputPort("applied_twist").size() == 6
    assert [estimator.GetOutputPort(name).size() for name in OUTPUTS] == [48, 1, 1, 48, 6, 1]
    assert estimator.probing_periods == 24  # 6 axes × (+δ, back, −δ, back).
    one_sided = NumericalInteractionEstimator(period=PERIOD, num_features=8,
                                              pattern="one_sided", num_probes=9)
    assert one_sided.probing_periods == 18
    joints = NumericalInteractionEstimator(period=PERIOD, num_features=8, motion_dim=4)
    assert [joints.GetOutputPort(name).size() for name in OUTPUTS] == [32, 1, 1, 32, 4, 1]
    assert joints.GetInputPort("applied_twist").size() == 4 and joints.probing_periods == 16
    given = NumericalInteractionEstimator(period=PERIOD, num_features=8, mode="broyden",
                                          initial_interaction=L_TRUE)
    assert given.probing_periods == 0


def test_batch_probing_gives_the_analytic_L_after_24_periods():
    estimator = NumericalInteractionEstimator(period=PERIOD, num_features=8,
                                              amplitude=1e-3)
    simulator, camera = _camera_loop(estimator)
    context = estimator.GetMyContextFromRoot(simulator.get_context())
    probes = probe_twists(6, 1e-3, "symmetric")
    schedule = np.stack([probes, -probes], axis=-1).reshape(6, 24).T / PERIOD
    probing, twists = [], []
    for k in range(30):
        _after_update(simulator, k)
        probing.append(eval_output(estimator, context, "probing")[0])
        twists.append(eval_output(estimator, context, "probe_twist"))
        if k < 24:  # No L̂ yet: zero, reported as rank 0 and cond inf.
            assert eval_output(estimator, context, "rank")[0] == 0
            assert eval_output(estimator, context, "condition_number")[0] == math.inf
    # The probe held over [t_k, t_(k+1)) for k = 0 … 23, then nothing.
    npt.assert_array_equal(probing, [1.0] * 24 + [0.0] * 6)
    npt.assert_allclose(twists[:24], schedule, rtol=1e-15, atol=0)
    npt.assert_array_equal(twists[24:], np.zeros((6, 6)))
    L = eval_output(estimator, context, "interaction_matrix").reshape(8, 6)
    assert _relative(L, L_TRUE) <= 1e-5
    L_pinv = eval_output(estimator, context, "interaction_matrix_pinv").reshape(6, 8)
    npt.assert_allclose(L_pinv, np.linalg.pinv(L), rtol=1e-9, atol=1e-11)
    assert _relative(L_pinv, np.linalg.pinv(L_TRUE)) <= 1e-5
    sv = np.linalg.svd(L_TRUE, compute_uv=False)
    npt.assert_allclose(eval_output(estimator, context, "condition_number")[0],
                        sv[0] / sv[-1], rtol=1e-5)
    assert eval_output(estimator, context, "rank")[0] == 6
    # Every probe went out and came back: the camera is where it started.
    X_WC = camera.GetOutputPort("X_WC").Eval(camera.GetMyContextFromRoot(
        simulator.get_context())).GetAsMatrix4()
    npt.assert_allclose(X_WC, np.eye(4), atol=1e-15)


def test_one_sided_probing_is_shorter_and_first_order():
    estimator = NumericalInteractionEstimator(period=PERIOD, num_features=8,
                                              amplitude=1e-3, pattern="one_sided")
    simulator, _ = _camera_loop(estimator)
    context = estimator.GetMyContextFromRoot(simulator.get_context())
    _after_update(simulator, 11)
    assert eval_output(estimator, context, "probing")[0] == 1.0
    _after_update(simulator, 12)
    assert eval_output(estimator, context, "probing")[0] == 0.0
    L = eval_output(estimator, context, "interaction_matrix").reshape(8, 6)
    assert 1e-5 < _relative(L, L_TRUE) < 1e-3  # O(δ) = 1.8e-4 measured.


@pytest.mark.parametrize("mode", ["batch", "broyden"])
def test_in_place_of_interaction_matrix_estimator(mode):
    estimator = NumericalInteractionEstimator(period=PERIOD, num_features=8,
                                              amplitude=1e-3, mode=mode)
    controller = VisualServoController(num_features=8, gain=0.5, period=PERIOD)
    simulator, _ = _camera_loop(estimator, controller)
    context = controller.GetMyContextFromRoot(simulator.get_context())
    _after_update(simulator, 24)  # Probed; the controller commanded zero so far.
    e_start = np.linalg.norm(eval_output(controller, context, "error"))
    npt.assert_allclose(e_start, np.linalg.norm(S0 - project_points(X_CdO, SQUARE)[0]),
                        rtol=1e-12)
    simulator.AdvanceTo(30.0)
    e_end = np.linalg.norm(eval_output(controller, context, "error"))
    if mode == "broyden":  # L̂ follows the camera: IBVS converges.
        assert e_end < 1e-5
    else:  # L̂ of the start pose, held: e falls, to where L̂⁺e = 0 (‖e‖ ≈ 0.01).
        assert e_end < 0.05 * e_start


def _joint_loop(estimator, J, source=None):
    """A linear joint-space plant: q ← q + period · q̇ and s = J q, sampled as the
    free camera is: the features at t_k include the motion held over the last
    period (the output passes D = period · J). q̇ is ``source``'s output, or the
    estimator's probe."""
    k, n = J.shape
    builder = DiagramBuilder()
    plant = builder.AddSystem(LinearSystem(np.eye(n), PERIOD * np.eye(n), J, PERIOD * J,
                                           time_period=PERIOD))
    builder.AddSystem(estimator)
    joint_velocity = estimator.GetOutputPort("probe_twist")
    if source is not None:
        joint_velocity = builder.AddSystem(source).get_output_port(0)
    builder.Connect(joint_velocity, plant.get_input_port())
    builder.Connect(joint_velocity, estimator.GetInputPort("applied_twist"))
    builder.Connect(plant.get_output_port(), estimator.GetInputPort("features"))
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    return simulator, estimator.GetMyContextFromRoot(simulator.get_context())


@pytest.mark.parametrize("pattern", ["symmetric", "one_sided"])
def test_joint_space_batch_recovers_a_linear_map(pattern):
    J = np.random.default_rng(5).normal(size=(8, 4))
    estimator = NumericalInteractionEstimator(period=PERIOD, num_features=8, motion_dim=4,
                                              amplitude=0.01, pattern=pattern)
    simulator, context = _joint_loop(estimator, J)
    _after_update(simulator, estimator.probing_periods)
    assert eval_output(estimator, context, "probing")[0] == 0.0
    J_hat = eval_output(estimator, context, "interaction_matrix").reshape(8, 4)
    npt.assert_allclose(J_hat, J, rtol=1e-10, atol=1e-10)
    npt.assert_allclose(eval_output(estimator, context, "interaction_matrix_pinv")
                        .reshape(4, 8), np.linalg.pinv(J), rtol=1e-9, atol=1e-9)


def test_joint_space_broyden_from_an_initial_estimate():
    rng = np.random.default_rng(6)
    J = rng.normal(size=(8, 4))
    estimator = NumericalInteractionEstimator(
        period=PERIOD, num_features=8, motion_dim=4, mode="broyden",
        initial_interaction=J + 0.5 * rng.normal(size=J.shape), min_motion=1e-6)
    # Sines of unrelated frequencies [rad/s]: each period's q̇ a new direction
    # (slow ones, nearly parallel from period to period, need thousands of steps).
    source = Sine(amplitudes=np.ones(4), frequencies=[5.0, 13.0, 29.0, 47.0],
                  phases=np.zeros(4))
    simulator, context = _joint_loop(estimator, J, source)
    simulator.AdvanceTo(200 * PERIOD)
    J_hat = eval_output(estimator, context, "interaction_matrix").reshape(8, 4)
    npt.assert_allclose(J_hat, J, atol=1e-10)
    npt.assert_array_equal(eval_output(estimator, context, "probing"), [0.0])


def _fixed_inputs(estimator, s, motion):
    context = estimator.CreateDefaultContext()
    estimator.GetInputPort("features").FixValue(context, np.asarray(s, float))
    estimator.GetInputPort("applied_twist").FixValue(context, np.asarray(motion, float))
    return context


def test_non_finite_features_give_zeros_and_inf_never_nan():
    estimator = NumericalInteractionEstimator(period=PERIOD, num_features=8,
                                              mode="broyden", initial_interaction=L_TRUE)
    context = _fixed_inputs(estimator, S0, np.zeros(6))
    npt.assert_allclose(eval_output(estimator, context, "interaction_matrix_pinv")
                        .reshape(6, 8), np.linalg.pinv(L_TRUE), rtol=1e-9, atol=1e-11)
    for bad in (np.nan, np.inf):
        estimator.GetInputPort("features").FixValue(context, np.where(
            np.arange(8) == 3, bad, S0))
        values = {name: eval_output(estimator, context, name) for name in OUTPUTS}
        assert values["condition_number"][0] == math.inf and values["rank"][0] == 0
        npt.assert_array_equal(values["interaction_matrix"], np.zeros(48))
        npt.assert_array_equal(values["interaction_matrix_pinv"], np.zeros(48))
        assert all(not np.isnan(value).any() for value in values.values())


def test_features_lost_while_probing_leave_L_zero():
    estimator = NumericalInteractionEstimator(period=PERIOD, num_features=8)
    simulator = Simulator(estimator, _fixed_inputs(estimator, np.full(8, np.nan),
                                                   np.zeros(6)))
    simulator.Initialize()
    _after_update(simulator, 30)
    context = simulator.get_context()
    assert eval_output(estimator, context, "probing")[0] == 0.0
    assert eval_output(estimator, context, "rank")[0] == 0
    estimator.GetInputPort("features").FixValue(context, S0)
    npt.assert_array_equal(eval_output(estimator, context, "interaction_matrix"),
                           np.zeros(48))
    assert eval_output(estimator, context, "condition_number")[0] == math.inf


@pytest.mark.parametrize("kwargs, name", [
    ({"period": 0.0}, "period"), ({"num_features": 0}, "num_features"),
    ({"mode": "online"}, "mode"), ({"motion_dim": 0}, "motion_dim"),
    ({"pattern": "central"}, "pattern"), ({"amplitude": 0.0}, "amplitude"),
    ({"amplitude": np.nan}, "amplitude"), ({"num_probes": 5}, "num_probes"),
    ({"probe_directions": np.eye(6)[:5]}, "probe_directions"),
    ({"probe_directions": np.eye(4), "motion_dim": 6}, "motion_dim"),
    ({"alpha": 0.0}, "alpha"), ({"alpha": 2.0}, "alpha"),
    ({"min_motion": -1.0}, "min_motion"), ({"rcond": 0.0}, "rcond"),
    ({"mode": "broyden", "initial_interaction": np.zeros((6, 8))}, "initial_interaction"),
    ({"initial_interaction": L_TRUE}, "initial_interaction"),
])
def test_bad_arguments_refused_by_name(kwargs, name):
    arguments = {"period": PERIOD, "num_features": 8, **kwargs}
    with pytest.raises(ValueError, match=f"^{name}") as error:
        NumericalInteractionEstimator(**arguments)
    assert "\n" not in str(error.value)


def test_broyden_waits_for_min_motion_and_updates_with_the_motion_accumulated():
    # Each period moves 0.4 × min_motion: the first two updates only add the
    # motion up; the third (1.2 × min_motion since the reference sample) is one
    # Broyden step (34.2.9) with the motion and the feature change over those
    # three periods, from the reference sample's s.
    from drake_vs.interaction.numerical import broyden_update

    rng = np.random.default_rng(11)
    L0 = L_TRUE + 0.3 * rng.normal(size=L_TRUE.shape)
    min_motion = 1e-3
    twist = rng.normal(size=6)
    twist *= 0.4 * min_motion / (PERIOD * np.linalg.norm(twist))
    estimator = NumericalInteractionEstimator(
        period=PERIOD, num_features=8, mode="broyden", initial_interaction=L0,
        min_motion=min_motion)
    simulator = Simulator(estimator, _fixed_inputs(estimator, S0, twist))
    simulator.Initialize()
    context = simulator.get_context()
    feature_step = rng.normal(size=8) * 1e-4
    _after_update(simulator, 0)  # The reference sample: s(t_0) = S0.
    for k in (1, 2):
        estimator.GetInputPort("features").FixValue(context, S0 + k * feature_step)
        _after_update(simulator, k)
        npt.assert_array_equal(
            eval_output(estimator, context, "interaction_matrix").reshape(8, 6), L0)
    estimator.GetInputPort("features").FixValue(context, S0 + 3 * feature_step)
    _after_update(simulator, 3)
    expected, updated = broyden_update(L0, 3 * feature_step, 3 * PERIOD * twist)
    assert updated
    npt.assert_allclose(
        eval_output(estimator, context, "interaction_matrix").reshape(8, 6), expected,
        rtol=1e-12, atol=1e-15)
