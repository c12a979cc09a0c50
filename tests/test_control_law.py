"""Tests of drake_vs.control (law, diagnostics, servo step) and
drake_vs.interaction.analytic."""

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.control import (
    ServoStatus,
    interaction_diagnostics,
    pseudo_inverse,
    saturate_twist,
    servo_step,
    servo_velocity,
    stability_margins,
)
from drake_vs.interaction.analytic import PointInteractionEstimator
from fixtures_reference_math import L_points


def _rng(seed):
    return np.random.default_rng(seed)


def _rank5_8x6(rng):
    return rng.normal(size=(8, 5)) @ rng.normal(size=(5, 6))


# ---------------------------------------------------------------- pseudo-inverse


@pytest.mark.parametrize("k", [8, 6, 4])
def test_pseudo_inverse_against_numpy(k):
    L = _rng(k).normal(size=(k, 6))
    L_pinv, rank, sv = pseudo_inverse(L)
    assert L_pinv.shape == (6, k)
    npt.assert_allclose(L_pinv, np.linalg.pinv(L, rcond=1e-6), atol=1e-12)
    assert rank == min(k, 6)
    npt.assert_allclose(sv, np.linalg.svd(L, compute_uv=False), rtol=1e-13)
    # Moore–Penrose identities.
    npt.assert_allclose(L @ L_pinv @ L, L, atol=1e-12)
    npt.assert_allclose(L_pinv @ L @ L_pinv, L_pinv, atol=1e-12)
    npt.assert_allclose(L @ L_pinv, (L @ L_pinv).T, atol=1e-12)
    npt.assert_allclose(L_pinv @ L, (L_pinv @ L).T, atol=1e-12)


def test_pseudo_inverse_rank_deficient():
    L = _rank5_8x6(_rng(1))
    L_pinv, rank, sv = pseudo_inverse(L)
    assert rank == 5
    assert sv.shape == (6,)
    assert sv[5] < 1e-6 * sv[0]
    npt.assert_allclose(L_pinv, np.linalg.pinv(L, rcond=1e-6), atol=1e-10)
    # The dropped direction: L⁺ L is a rank-5 projector, not the identity.
    P = L_pinv @ L
    npt.assert_allclose(P @ P, P, atol=1e-10)
    npt.assert_allclose(np.trace(P), 5.0, atol=1e-10)
    npt.assert_allclose(L @ L_pinv @ L, L, atol=1e-10)
    assert np.all(np.isfinite(L_pinv))


def test_pseudo_inverse_batched():
    rng = _rng(2)
    L = rng.normal(size=(5, 8, 6))
    L[3] = _rank5_8x6(rng)
    L_pinv, rank, sv = pseudo_inverse(L)
    assert L_pinv.shape == (5, 6, 8)
    assert rank.shape == (5,) and sv.shape == (5, 6)
    npt.assert_array_equal(rank, [6, 6, 6, 5, 6])
    for i in range(5):
        npt.assert_allclose(L_pinv[i], np.linalg.pinv(L[i], rcond=1e-6), atol=1e-10)


# ---------------------------------------------------------------- law


def test_servo_velocity():
    rng = _rng(3)
    L_pinv = rng.normal(size=(6, 8))
    e = rng.normal(size=8)
    npt.assert_allclose(servo_velocity(L_pinv, e, 0.5), -0.5 * L_pinv @ e, atol=1e-14)
    # Batched, with one gain per sample.
    Lb = rng.normal(size=(5, 6, 8))
    eb = rng.normal(size=(5, 8))
    gains = rng.uniform(0.1, 2.0, size=5)
    v = servo_velocity(Lb, eb, gains)
    assert v.shape == (5, 6)
    for i in range(5):
        npt.assert_allclose(v[i], -gains[i] * Lb[i] @ eb[i], atol=1e-14)
    npt.assert_allclose(servo_velocity(Lb, eb, 0.3), -0.3 * np.einsum("nij,nj->ni", Lb, eb),
                        atol=1e-14)


def test_saturate_twist():
    v_c = np.array([3.0, 0.0, 4.0, 0.0, 0.5, 0.0])  # ‖v‖ = 5, ‖ω‖ = 0.5.
    out, scale = saturate_twist(v_c, max_linear_speed=1.0, max_angular_speed=1.0)
    npt.assert_allclose(scale, 0.2, rtol=1e-15)
    npt.assert_allclose(out, 0.2 * v_c, rtol=1e-15)
    npt.assert_allclose(np.linalg.norm(out[:3]), 1.0, rtol=1e-15)
    # The angular limit binds.
    v_c = np.array([0.1, 0.0, 0.0, 0.0, 0.0, 2.0])
    out, scale = saturate_twist(v_c, max_linear_speed=1.0, max_angular_speed=0.5)
    npt.assert_allclose(scale, 0.25, rtol=1e-15)
    npt.assert_allclose(np.linalg.norm(out[3:]), 0.5, rtol=1e-15)
    # Direction kept.
    npt.assert_allclose(out / np.linalg.norm(out), v_c / np.linalg.norm(v_c), rtol=1e-15)
    # Under the limits, and with no limits: unchanged, scale 1.
    v_c = np.array([0.1, -0.2, 0.3, 0.01, 0.02, -0.03])
    out, scale = saturate_twist(v_c, 1.0, 1.0)
    npt.assert_array_equal(out, v_c)
    assert scale == 1.0
    out, scale = saturate_twist(10 * v_c)
    npt.assert_array_equal(out, 10 * v_c)
    # A zero twist stays zero and finite.
    out, scale = saturate_twist(np.zeros(6), 1.0, 1.0)
    npt.assert_array_equal(out, np.zeros(6))
    assert scale == 1.0


def test_saturate_twist_batched():
    rng = _rng(4)
    v_c = rng.normal(size=(7, 6)) * 3
    out, scale = saturate_twist(v_c, 0.5, 0.8)
    assert out.shape == (7, 6) and scale.shape == (7,)
    lin = np.linalg.norm(v_c[:, :3], axis=1)
    ang = np.linalg.norm(v_c[:, 3:], axis=1)
    npt.assert_allclose(scale, np.minimum(1.0, np.minimum(0.5 / lin, 0.8 / ang)), rtol=1e-15)
    assert np.all(np.linalg.norm(out[:, :3], axis=1) <= 0.5 + 1e-12)
    assert np.all(np.linalg.norm(out[:, 3:], axis=1) <= 0.8 + 1e-12)


# ---------------------------------------------------------------- diagnostics


def test_interaction_diagnostics():
    rng = _rng(5)
    for k in (8, 6, 4):
        L = rng.normal(size=(k, 6))
        d = interaction_diagnostics(L)
        sv = np.linalg.svd(L, compute_uv=False)
        assert d.rank == min(k, 6)
        npt.assert_allclose(d.singular_values, sv, rtol=1e-13)
        npt.assert_allclose(d.condition_number, sv[0] / sv[-1], rtol=1e-12)
    d = interaction_diagnostics(_rank5_8x6(rng))
    assert d.rank == 5
    assert d.condition_number == np.inf
    d = interaction_diagnostics(np.zeros((8, 6)) + np.eye(8, 6) * [1, 1, 1, 1, 1, 0])
    assert d.condition_number == np.inf
    # Batched.
    Lb = rng.normal(size=(3, 8, 6))
    Lb[1] = _rank5_8x6(rng)
    d = interaction_diagnostics(Lb)
    npt.assert_array_equal(d.rank, [6, 5, 6])
    sv0 = np.linalg.svd(Lb[0], compute_uv=False)
    npt.assert_allclose(d.condition_number[0], sv0[0] / sv0[-1], rtol=1e-12)
    assert d.condition_number[1] == np.inf


def test_stability_margins_true_interaction_matrix():
    rng = _rng(6)
    L_e = rng.normal(size=(8, 6))
    m = stability_margins(np.linalg.pinv(L_e), L_e)
    # L⁺ L = I for full column rank: local margin 1.
    npt.assert_allclose(m["local"], 1.0, atol=1e-12)
    # k = 8 > 6: L_e L⁺ is an 8×8 projector of rank 6, with a non-trivial null space,
    # so the global condition (34.13) cannot hold: margin ≤ 0 (≈ 0).
    assert m["global_"] <= 1e-12
    npt.assert_allclose(m["global_"], 0.0, atol=1e-12)
    # k = 6: both are the identity.
    L6 = rng.normal(size=(6, 6))
    m6 = stability_margins(np.linalg.inv(L6), L6)
    npt.assert_allclose(m6["local"], 1.0, atol=1e-12)
    npt.assert_allclose(m6["global_"], 1.0, atol=1e-12)


def test_stability_margins_rank_deficient_estimate():
    rng = _rng(7)
    L_e = rng.normal(size=(8, 6))
    U, sv, Vt = np.linalg.svd(L_e, full_matrices=False)
    sv[-1] = 0.0
    L_hat = U @ np.diag(sv) @ Vt  # rank 5
    m = stability_margins(np.linalg.pinv(L_hat, rcond=1e-6), L_e)
    assert m["local"] <= 1e-12
    # A poor (sign-flipped) estimate gives a negative local margin.
    m_bad = stability_margins(-np.linalg.pinv(L_e), L_e)
    npt.assert_allclose(m_bad["local"], -1.0, atol=1e-12)


def test_stability_margins_against_definition():
    # λ_min of the symmetric part: the minimum of xᵀ M x over unit x.
    rng = _rng(8)
    L_e = rng.normal(size=(8, 6))
    L_hat_pinv = np.linalg.pinv(L_e + 0.3 * rng.normal(size=(8, 6)))
    M = L_hat_pinv @ L_e
    m = stability_margins(L_hat_pinv, L_e)
    xs = rng.normal(size=(20000, 6))
    xs /= np.linalg.norm(xs, axis=1, keepdims=True)
    quad = np.einsum("ni,ij,nj->n", xs, M, xs)
    assert m["local"] <= quad.min() + 1e-12
    npt.assert_allclose(m["local"], quad.min(), atol=0.05)


# ---------------------------------------------------------------- L̂ estimator


S_STAR = np.array([-0.1, -0.1, 0.1, -0.1, 0.1, 0.1, -0.1, 0.1])
Z_STAR = np.array([0.5, 0.5, 0.5, 0.5])


def test_estimator_modes():
    rng = _rng(9)
    s = rng.normal(scale=0.2, size=8)
    Z = rng.uniform(0.4, 1.5, size=4)
    L_star = L_points(S_STAR, Z_STAR)
    L_cur = L_points(s, Z)
    npt.assert_allclose(PointInteractionEstimator("desired", S_STAR, Z_STAR)(s, Z), L_star,
                        atol=1e-14)
    npt.assert_allclose(PointInteractionEstimator("current", S_STAR, Z_STAR)(s, Z), L_cur,
                        atol=1e-14)
    npt.assert_allclose(PointInteractionEstimator("mean", S_STAR, Z_STAR)(s, Z),
                        0.5 * (L_cur + L_star), atol=1e-14)
    # 'desired' ignores s and Z, also batched.
    sb = rng.normal(scale=0.2, size=(3, 8))
    Zb = rng.uniform(0.4, 1.5, size=(3, 4))
    Ld = PointInteractionEstimator("desired", S_STAR, Z_STAR)(sb, Zb)
    assert Ld.shape == (3, 8, 6)
    for i in range(3):
        npt.assert_allclose(Ld[i], L_star, atol=1e-14)
    Lc = PointInteractionEstimator("current", S_STAR, Z_STAR)(sb, Zb)
    Lm = PointInteractionEstimator("mean", S_STAR, Z_STAR)(sb, Zb)
    for i in range(3):
        npt.assert_allclose(Lc[i], L_points(sb[i], Zb[i]), atol=1e-14)
        npt.assert_allclose(Lm[i], 0.5 * (L_points(sb[i], Zb[i]) + L_star), atol=1e-14)


@pytest.mark.parametrize("args", [
    ("bogus", S_STAR, Z_STAR),
    ("current", S_STAR[:7], Z_STAR),
    ("current", S_STAR, Z_STAR[:3]),
    ("current", S_STAR.reshape(4, 2), Z_STAR),
    ("desired", S_STAR, np.array([0.5, 0.0, 0.5, 0.5])),
    ("desired", S_STAR, np.array([0.5, -1.0, 0.5, 0.5])),
    ("mean", np.where(np.arange(8) == 3, np.nan, S_STAR), Z_STAR),
    ("mean", S_STAR, np.array([0.5, np.inf, 0.5, 0.5])),
    ("mean", S_STAR, np.array([0.5, np.nan, 0.5, 0.5])),
])
def test_estimator_invalid(args):
    with pytest.raises(ValueError):
        PointInteractionEstimator(*args)


# ---------------------------------------------------------------- servo_step


def _servo_setup(seed=10):
    rng = _rng(seed)
    L = rng.normal(size=(8, 6))
    s = rng.normal(size=8)
    s_star = rng.normal(size=8)
    return np.linalg.pinv(L), s, s_star


def test_servo_step_ok():
    L_pinv, s, s_star = _servo_setup()
    cmd = servo_step(s, s_star, L_pinv, 0.5, visible=np.ones(4), condition_number=10.0,
                     convergence_threshold=1e-3)
    assert cmd.status == ServoStatus.OK
    npt.assert_allclose(cmd.camera_twist, -0.5 * L_pinv @ (s - s_star), atol=1e-14)
    npt.assert_allclose(cmd.error, s - s_star, atol=0)


def test_servo_step_features_lost_visibility():
    L_pinv, s, s_star = _servo_setup()
    cmd = servo_step(s, s_star, L_pinv, 0.5, visible=np.array([1.0, 1.0, 0.0, 1.0]))
    assert cmd.status == ServoStatus.FEATURES_LOST
    npt.assert_array_equal(cmd.camera_twist, np.zeros(6))
    npt.assert_allclose(cmd.error, s - s_star, atol=0)


def test_servo_step_features_lost_nan():
    L_pinv, s, s_star = _servo_setup()
    s = s.copy()
    s[5] = np.nan
    cmd = servo_step(s, s_star, L_pinv, 0.5, visible=np.ones(4))
    assert cmd.status == ServoStatus.FEATURES_LOST
    npt.assert_array_equal(cmd.camera_twist, np.zeros(6))
    assert np.all(np.isfinite(cmd.error))
    assert cmd.error[5] == 0.0
    mask = np.arange(8) != 5
    npt.assert_allclose(cmd.error[mask], (s - s_star)[mask], atol=0)
    # An inf is handled the same way.
    s[5] = np.inf
    cmd = servo_step(s, s_star, L_pinv, 0.5)
    assert cmd.status == ServoStatus.FEATURES_LOST
    assert np.all(np.isfinite(cmd.error))
    npt.assert_array_equal(cmd.camera_twist, np.zeros(6))


def test_servo_step_converged():
    L_pinv, s, _ = _servo_setup()
    s_star = s + 1e-5
    cmd = servo_step(s, s_star, L_pinv, 0.5, convergence_threshold=1e-3)
    assert cmd.status == ServoStatus.CONVERGED
    npt.assert_allclose(cmd.camera_twist, -0.5 * L_pinv @ (s - s_star), atol=1e-16)
    # Just above the threshold: not converged.
    cmd = servo_step(s, s + 1e-3, L_pinv, 0.5, convergence_threshold=1e-3)
    assert cmd.status == ServoStatus.OK


def test_servo_step_singular_keeps_command():
    rng = _rng(11)
    L = _rank5_8x6(rng)
    L_pinv = np.linalg.pinv(L, rcond=1e-6)
    s = rng.normal(size=8)
    s_star = rng.normal(size=8)
    cmd = servo_step(s, s_star, L_pinv, 0.5, condition_number=np.inf)
    assert cmd.status == ServoStatus.SINGULAR
    assert np.all(np.isfinite(cmd.camera_twist))
    npt.assert_allclose(cmd.camera_twist, -0.5 * L_pinv @ (s - s_star), atol=1e-12)
    cmd = servo_step(s, s_star, L_pinv, 0.5, condition_number=np.nan)
    assert cmd.status == ServoStatus.SINGULAR
    cmd = servo_step(s, s_star, L_pinv, 0.5, condition_number=1e7,
                     max_condition_number=1e6)
    assert cmd.status == ServoStatus.SINGULAR


def test_servo_step_nan_pseudo_inverse():
    L_pinv, s, s_star = _servo_setup()
    L_pinv = L_pinv.copy()
    L_pinv[2, 3] = np.nan
    cmd = servo_step(s, s_star, L_pinv, 0.5)
    assert cmd.status == ServoStatus.SINGULAR
    npt.assert_array_equal(cmd.camera_twist, np.zeros(6))
    assert np.all(np.isfinite(cmd.error))


def test_pseudo_inverse_never_hands_lapack_a_non_finite_matrix():
    """LAPACK's SVD can loop forever on inf/NaN, so this runs in a subprocess with a
    timeout: a hang fails the test instead of stalling the suite."""
    import subprocess
    import sys

    code = (
        "import numpy as np\n"
        "from drake_vs.control.law import pseudo_inverse\n"
        "L = np.ones((3, 8, 6)); L[1, 0, 0] = np.inf; L[2, 3, 3] = np.nan\n"
        "P, rank, sv = pseudo_inverse(L)\n"
        "assert list(rank) == [1, 0, 0] and np.isfinite(P).all()\n"
        "P, rank, sv = pseudo_inverse(L[1])\n"
        "assert rank == 0 and np.isfinite(P).all() and not P.any()\n"
    )
    result = subprocess.run([sys.executable, "-c", code], timeout=60,
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_servo_step_feedforward_of_the_error_time_derivative():
    # 34.31: v = −λ L̂⁺ e − L̂⁺ ∂ê/∂t; for a planned s*(t), ∂e/∂t = −ṡ*.
    L_pinv, s, s_star = _servo_setup()
    de_dt = np.linspace(-0.3, 0.4, 8)
    cmd = servo_step(s, s_star, L_pinv, 0.5, error_time_derivative=de_dt)
    npt.assert_allclose(cmd.camera_twist,
                        -0.5 * L_pinv @ (s - s_star) - L_pinv @ de_dt, atol=1e-14)
    assert cmd.status == ServoStatus.OK
    # e = 0 but the target moves: the command is the feed-forward alone.
    cmd = servo_step(s, s, L_pinv, 0.5, error_time_derivative=de_dt)
    npt.assert_allclose(cmd.camera_twist, -L_pinv @ de_dt, atol=1e-14)
    # A non-finite feed-forward never reaches the twist.
    de_dt[2] = np.nan
    cmd = servo_step(s, s_star, L_pinv, 0.5, error_time_derivative=de_dt)
    npt.assert_array_equal(cmd.camera_twist, np.zeros(6))
    assert cmd.status == ServoStatus.SINGULAR


@pytest.mark.parametrize("mode", ["current", "desired", "mean"])
def test_with_interaction_mode_matches_the_point_estimator(mode):
    # For image points, wrapping the pose → features function must give the same
    # L̂ as the (s, Z) estimator, written independently.
    from drake_vs.features.feature_set import FeatureSet
    from drake_vs.features.points import point_interaction_matrix, project_points
    from drake_vs.interaction.analytic import with_interaction_mode

    p_OP = np.array([[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]])
    X_CdO = np.eye(4)
    X_CdO[2, 3] = 0.75
    X_CO = np.eye(4)
    X_CO[:3, :3] = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    X_CO[:3, 3] = [0.05, -0.02, 0.9]
    s_star, Z_star = project_points(X_CdO, p_OP)

    def points(X):
        s, Z = project_points(X, p_OP)
        return FeatureSet(s=s, s_star=s_star, L=point_interaction_matrix(s, Z))

    s, Z = project_points(X_CO, p_OP)
    expected = PointInteractionEstimator(mode, s_star, Z_star)(s, Z)
    npt.assert_allclose(with_interaction_mode(points, mode, X_CdO)(X_CO).L, expected,
                        atol=1e-15)
    with pytest.raises(ValueError, match="interaction mode"):
        with_interaction_mode(points, "median", X_CdO)


def test_mark_lost_is_the_one_handling_of_unmeasurable_poses():
    from drake_vs.features.feature_set import FeatureSet, mark_lost

    fs = FeatureSet(s=np.ones((2, 4)), s_star=np.zeros(4), L=np.ones((2, 4, 6)))
    ok = np.array([True, False])
    lost = mark_lost(fs, ok, "nan", "unused")
    assert np.all(lost.s[0] == 1) and np.all(np.isnan(lost.s[1]))
    assert np.all(lost.L[1] == 0) and np.all(lost.L[0] == 1)
    assert mark_lost(fs, np.array([True, True]), "raise", "unused") is fs
    with pytest.raises(ValueError, match="point behind"):
        mark_lost(fs, ok, "raise", "a point behind the camera")
    with pytest.raises(ValueError, match="invalid must be"):
        mark_lost(fs, ok, "ignore", "")
