"""Layer-3 tests of the LqgServoController: one sample at a time with fixed inputs
(expected values written out with numpy and the scalar Riccati closed forms), its
statuses, and closed loops of FreeFlyingCamera + PointProjector from the ViSP
tutorial start, without noise and with 1 px of noise against plain IBVS."""

import dataclasses
import math
import typing

import numpy as np
import numpy.testing as npt
import pytest
from pydrake.common.schema import Transform
from pydrake.common.yaml import yaml_load_typed
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_vs.camera_model import PinholeCamera
from drake_vs.control.lqg import input_weight_for_gain
from drake_vs.control.status import ServoStatus
from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.spatial import se3_exp
from drake_vs.systems import (FreeFlyingCamera, InteractionMatrixEstimator, PointProjector,
                              VisualServoController)
from drake_vs.systems import lqg_servo_controller as lqg_module
from drake_vs.systems.feature_noise import FeatureNoise
from drake_vs.systems.lqg_servo_controller import LqgServoController
from fixtures_paths import DIAGRAMS


@dataclasses.dataclass
class _TutorialFields:
    """The fields of a free-camera scenario this test reads (the rest ignored)."""

    target_points: list[list[float]] = dataclasses.field(default_factory=list)
    X_CO_initial: Transform = dataclasses.field(default_factory=Transform)
    X_CO_desired: Transform = dataclasses.field(default_factory=Transform)
    period: float = 0.0
    gain: float = 0.0


class Tutorial(typing.NamedTuple):
    """The ViSP tutorial start of diagrams/free_camera_tutorial.yaml, seen by the
    free-camera scenarios' default camera (640 × 480, 60° vertical field)."""

    p_OP: np.ndarray
    X_CO_initial: object
    s_star: np.ndarray
    Z_star: np.ndarray
    focal_px: float
    period: float
    gain: float


def _load_tutorial():
    fields = yaml_load_typed(schema=_TutorialFields, allow_yaml_with_no_schema=True,
                             filename=DIAGRAMS / "free_camera_tutorial.yaml")
    p_OP = np.array(fields.target_points)
    s_star, Z_star = project_points(
        fields.X_CO_desired.GetDeterministicValue().GetAsMatrix4(), p_OP)
    return Tutorial(p_OP, fields.X_CO_initial.GetDeterministicValue(), s_star, Z_star,
                    PinholeCamera.FromFovY(640, 480, 60.0).focal_x, fields.period,
                    fields.gain)


TUTORIAL = _load_tutorial()
T = TUTORIAL.period        # 0.04 s
GAIN = TUTORIAL.gain       # λ = 0.5
K = 2 * len(TUTORIAL.p_OP)
SIGMA_N = 1.0 / TUTORIAL.focal_px   # 1 px, normalised.
SIGMA_W = 1e-3 * SIGMA_N            # The filter's gain ≈ σ_w/σ_n = 1e-3.


class ServoLoop:
    """FreeFlyingCamera → PointProjector (→ FeatureNoise) → L̂ (current) → either
    law; L̂ from the measured (noisy) features and the true depths."""

    def __init__(self, controller, noise_px=0.0, seed=0):
        builder = DiagramBuilder()
        camera = builder.AddSystem(FreeFlyingCamera(period=T))
        projector = builder.AddSystem(PointProjector(p_OP=TUTORIAL.p_OP,
                                                     X_WO=TUTORIAL.X_CO_initial))
        estimator = builder.AddSystem(InteractionMatrixEstimator(
            mode="current", desired_features=TUTORIAL.s_star,
            desired_depths=TUTORIAL.Z_star))
        builder.AddSystem(controller)
        desired = builder.AddSystem(ConstantVectorSource(TUTORIAL.s_star))
        builder.Connect(camera.GetOutputPort("X_WC"), projector.GetInputPort("X_WC"))
        measured = projector.GetOutputPort("features")
        if noise_px > 0:
            noise = builder.AddSystem(FeatureNoise.FromPixels(
                num_features=K, std_px=noise_px, focal_length_px=TUTORIAL.focal_px,
                period=T, seed=seed))
            builder.Connect(measured, noise.GetInputPort("features"))
            measured = noise.GetOutputPort("noisy_features")
        builder.Connect(measured, estimator.GetInputPort("features"))
        builder.Connect(projector.GetOutputPort("depths"), estimator.GetInputPort("depths"))
        builder.Connect(measured, controller.GetInputPort("features"))
        builder.Connect(desired.get_output_port(),
                        controller.GetInputPort("desired_features"))
        L_name = ("interaction_matrix" if controller.HasInputPort("interaction_matrix")
                  else "interaction_matrix_pinv")
        builder.Connect(estimator.GetOutputPort(L_name), controller.GetInputPort(L_name))
        builder.Connect(controller.GetOutputPort("camera_twist"),
                        camera.GetInputPort("camera_twist"))
        self.simulator = Simulator(builder.Build())
        root = self.simulator.get_context()
        self.controller, self.controller_context = (
            controller, controller.GetMyContextFromRoot(root))
        self._projector, self._projector_context = (
            projector, projector.GetMyContextFromRoot(root))
        self._camera, self._camera_context = camera, camera.GetMyContextFromRoot(root)

    def true_features(self):
        return self._projector.GetOutputPort("features").Eval(self._projector_context)

    def true_depths(self):
        return self._projector.GetOutputPort("depths").Eval(self._projector_context)

    def X_WC(self):
        return self._camera.GetOutputPort("X_WC").Eval(self._camera_context)


def pixel_error_of_loop(loop, steps):
    """The true (noise-free) RMS pixel distance to s* after k periods, k < steps."""
    px = np.empty(steps)
    for k in range(steps):
        loop.simulator.AdvanceTo(k * T)
        e = (loop.true_features() - TUTORIAL.s_star).reshape(-1, 2)
        px[k] = TUTORIAL.focal_px * math.sqrt(np.mean(np.sum(e * e, axis=1)))
    return px


def first_sample_below(px, level):
    below = np.flatnonzero(px < level)
    return int(below[0]) if below.size else None


S_STAR = TUTORIAL.s_star
# The target seen from a pose with every twist component off the desired one.
S, Z = project_points(se3_exp([0.02, -0.01, 0.9, 0.05, -0.03, 0.1], 1.0), TUTORIAL.p_OP)
L_HAT = point_interaction_matrix(S, Z)


def _controller(**kwargs):
    args = dict(num_features=K, period=T, Q=1.0, R=input_weight_for_gain(GAIN, T),
                process_noise_std=SIGMA_W, measurement_noise_std=SIGMA_N)
    args.update(kwargs)
    return LqgServoController(**args)


def _context(controller, s=S, L=L_HAT, visibility=None, cond=None):
    context = controller.CreateDefaultContext()
    controller.GetInputPort("features").FixValue(context, np.asarray(s, float))
    controller.GetInputPort("desired_features").FixValue(context, S_STAR)
    controller.GetInputPort("interaction_matrix").FixValue(context, np.ravel(L))
    if visibility is not None:
        controller.GetInputPort("visibility").FixValue(context,
                                                      np.asarray(visibility, float))
    if cond is not None:
        controller.GetInputPort("condition_number").FixValue(context, [float(cond)])
    return context


def _sample(controller, context):
    """Runs the controller's periodic update once; returns its outputs."""
    context.SetDiscreteState(controller.EvalUniquePeriodicDiscreteUpdate(context))
    out = {name: controller.GetOutputPort(name).Eval(context).copy() for name in (
        "camera_twist", "error", "status", "gain_solves", "estimated_error")}
    out["status"] = ServoStatus(int(out["status"][0]))
    return out


def test_ports_match_the_visual_servo_controller_where_they_make_sense():
    controller = _controller(num_visibility_flags=4)
    for name, size in (("features", K), ("desired_features", K),
                       ("interaction_matrix", 6 * K), ("visibility", 4),
                       ("condition_number", 1)):
        assert controller.GetInputPort(name).size() == size
    for name, size in (("camera_twist", 6), ("error", K), ("status", 1),
                       ("gain_solves", 1), ("estimated_error", K)):
        assert controller.GetOutputPort(name).size() == size
    assert not controller.HasAnyDirectFeedthrough()  # Outputs are state.
    assert not _controller().HasInputPort("visibility")


def _scalar_kalman_gain(w, v):
    """x⁺ = x + w, y = x + n: P² − w P − w v = 0, L = P / (P + v)."""
    P = (w + math.sqrt(w * w + 4 * w * v)) / 2
    return P / (P + v)


def test_first_two_samples_written_out():
    controller = _controller()
    npt.assert_allclose(controller.lqr_gain, GAIN * np.eye(6), rtol=1e-9)
    context = _context(controller)
    e = S - S_STAR
    L_pinv = np.linalg.pinv(L_HAT)
    first = _sample(controller, context)
    v0 = -GAIN * L_pinv @ e  # The filter starts from the first measurement.
    assert np.abs(v0).min() > 1e-3
    npt.assert_allclose(first["camera_twist"], v0, rtol=1e-8)
    npt.assert_array_equal(first["error"], e)
    npt.assert_array_equal(first["estimated_error"], e)
    assert first["status"] == ServoStatus.OK and first["gain_solves"][0] == 1
    # Second sample, same measurement: the prior moved by T L̂ v0 and is pulled
    # back toward e by the warm-start gain ℓ + (1 − ℓ)/2.
    second = _sample(controller, context)
    ell = _scalar_kalman_gain(SIGMA_W**2, SIGMA_N**2)
    prior = e + T * L_HAT @ v0
    e_hat = prior + (ell + (1 - ell) / 2) * (e - prior)
    npt.assert_allclose(second["estimated_error"], e_hat, rtol=1e-7)
    npt.assert_allclose(second["camera_twist"], -GAIN * L_pinv @ e_hat, rtol=1e-7)
    assert second["gain_solves"][0] == 1  # L̂ unchanged: no re-solve.


@pytest.mark.parametrize("change, solves", [(0.01, 1), (0.2, 2)])
def test_gains_are_resolved_when_L_changed_beyond_the_threshold(change, solves):
    controller = _controller(resolve_threshold=0.05, twist_noise_std=0.01)
    context = _context(controller)
    _sample(controller, context)
    controller.GetInputPort("interaction_matrix").FixValue(
        context, (L_HAT * (1 + change)).ravel())
    assert _sample(controller, context)["gain_solves"][0] == solves


def test_features_lost_gives_a_zero_twist():
    controller = _controller(num_visibility_flags=4)
    out = _sample(controller, _context(controller, visibility=[1, 1, 0, 1]))
    assert out["status"] == ServoStatus.FEATURES_LOST
    npt.assert_array_equal(out["camera_twist"], np.zeros(6))
    s = S.copy()
    s[3] = math.nan
    out = _sample(controller, _context(controller, s=s, visibility=np.ones(4)))
    assert out["status"] == ServoStatus.FEATURES_LOST
    npt.assert_array_equal(out["camera_twist"], np.zeros(6))
    assert np.all(np.isfinite(out["error"])) and out["error"][3] == 0.0


def test_rank_five_L_of_eight_features_is_singular_without_any_solve(monkeypatch):
    calls = []
    monkeypatch.setattr(lqg_module, "kalman_gain",
                        lambda *args: calls.append(args) or np.eye(K))
    L_rank5 = L_HAT.copy()
    L_rank5[:, 5] = L_rank5[:, 4]
    assert np.linalg.matrix_rank(L_rank5) == 5
    controller = _controller()
    context = _context(controller, L=L_rank5)
    for _ in range(3):  # The process survives, every sample.
        out = _sample(controller, context)
        assert out["status"] == ServoStatus.SINGULAR
        npt.assert_array_equal(out["camera_twist"], np.zeros(6))
    assert out["gain_solves"][0] == 0 and calls == []


@pytest.mark.parametrize("L, cond", [(np.full((K, 6), math.nan), None),
                                     (np.full((K, 6), math.inf), None),
                                     (L_HAT, 1e9), (L_HAT, math.nan)])
def test_non_finite_or_ill_conditioned_L_is_singular(L, cond):
    controller = _controller()
    out = _sample(controller, _context(controller, L=L, cond=cond))
    assert out["status"] == ServoStatus.SINGULAR
    npt.assert_array_equal(out["camera_twist"], np.zeros(6))


def test_converged_below_the_threshold():
    controller = _controller(convergence_threshold=1e-3)
    out = _sample(controller, _context(controller, s=S_STAR + 1e-4))
    assert out["status"] == ServoStatus.CONVERGED


@pytest.mark.parametrize("kwargs, message", [
    (dict(Q=-np.eye(6)), "Q: must be positive semi-definite"),
    (dict(Q=np.diag([1.0, 1, 1, 1, 1, 0])), "Q: \\(A, Q\\^½\\) is not detectable"),
    (dict(R=np.diag([1.0, 1, 1, 1, 1, 0])), "R: must be positive definite"),
    (dict(R=0.0), "R: must be positive"),
    (dict(num_features=4), "num_features: must be an integer ≥ 6"),
    (dict(process_noise_std=0.0), "process_noise_std: must be positive"),
    (dict(measurement_noise_std=np.ones(3)), r"measurement_noise_std: expected shape"),
    (dict(twist_noise_std=-1.0), "twist_noise_std: must be positive"),
    (dict(resolve_threshold=-0.1), "resolve_threshold: must be ≥ 0"),
])
def test_bad_parameters_are_refused_by_name(kwargs, message):
    with pytest.raises(ValueError, match="^" + message):
        _controller(**kwargs)


def test_the_twist_computed_at_t_k_acts_over_the_next_period():
    """The delay model: no period of delay between sample and motion."""
    loop = ServoLoop(_controller())
    loop.simulator.AdvanceTo(0.0)  # The sample at t = 0.
    v0 = loop.controller.GetOutputPort("camera_twist").Eval(loop.controller_context)
    s0 = loop.true_features()
    npt.assert_allclose(v0, -GAIN * np.linalg.pinv(
        point_interaction_matrix(s0, loop.true_depths())) @ (s0 - TUTORIAL.s_star),
        rtol=1e-8)
    loop.simulator.AdvanceTo(T)
    npt.assert_allclose(loop.X_WC().GetAsMatrix4(), se3_exp(v0, T), atol=1e-14)


def test_closed_loop_converges_from_the_tutorial_start_without_noise():
    controller = _controller(convergence_threshold=1e-6)
    px = pixel_error_of_loop(ServoLoop(controller), 1000)
    ibvs = pixel_error_of_loop(ServoLoop(
        VisualServoController(num_features=K, gain=GAIN, period=T)), 1000)
    assert px[-1] < 1e-6 * TUTORIAL.focal_px  # ‖e‖ < 1e-6 (normalised) and below.
    # Noise-free, the prediction is near-exact: the LQR's IBVS-equivalent path.
    assert first_sample_below(px, 1.0) == first_sample_below(ibvs, 1.0)
    npt.assert_allclose(px, ibvs, atol=1e-3)


def test_with_1px_noise_lqg_keeps_the_true_error_lower_than_ibvs():
    """Same gain, same noise draws: both reach 1 px of true (noise-free) error
    within 10 % of the same time; at steady state (samples 500–2000, 20–80 s)
    the LQG's true RMS pixel error is at most half the IBVS law's."""
    steps, seed = 2000, 5
    lqg = pixel_error_of_loop(ServoLoop(_controller(), noise_px=1.0, seed=seed), steps)
    ibvs = pixel_error_of_loop(ServoLoop(
        VisualServoController(num_features=K, gain=GAIN, period=T),
        noise_px=1.0, seed=seed), steps)
    t_lqg, t_ibvs = first_sample_below(lqg, 1.0), first_sample_below(ibvs, 1.0)
    assert abs(t_lqg - t_ibvs) <= 0.1 * t_ibvs, (t_lqg, t_ibvs)
    rms_lqg = math.sqrt(np.mean(lqg[500:] ** 2))
    rms_ibvs = math.sqrt(np.mean(ibvs[500:] ** 2))
    ratio = rms_lqg / rms_ibvs
    print(f"1 px noise: 1 px reached at samples {t_lqg} (LQG) / {t_ibvs} (IBVS); "
          f"steady true RMS {rms_lqg:.4f} / {rms_ibvs:.4f} px, ratio {ratio:.3f}")
    assert ratio <= 0.5, ratio
