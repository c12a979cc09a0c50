"""Tests of drake_vs.control.trajectory: planned features s*(t) (34.5.3) and the
law with the feed-forward term v_c = −λ L̂⁺ e + L̂⁺ ṡ*."""

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.control import pseudo_inverse
from drake_vs.control.trajectory import (
    PROFILES,
    plan_feature_trajectory,
    tracking_velocity,
)
from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.spatial import inverse_pose, se3_exp
from fixtures_geometry import GAIN, PERIOD, SQUARE, X_CO_INITIAL, X_CdO

S0, _ = project_points(X_CO_INITIAL, SQUARE)
S_FINAL, _ = project_points(X_CdO, SQUARE)


@pytest.mark.parametrize("profile", PROFILES)
def test_plan_end_points_and_velocity_by_finite_differences(profile):
    plan = plan_feature_trajectory(S0, S_FINAL, 4.0, profile=profile)
    npt.assert_array_equal(plan.value(0.0), S0)  # s*(0) = s(0)
    npt.assert_allclose(plan.value(4.0), S_FINAL, atol=1e-15)
    npt.assert_allclose(plan.value(7.0), S_FINAL, atol=1e-15)
    npt.assert_array_equal(plan.velocity(-1.0), 0.0)
    npt.assert_array_equal(plan.velocity(5.0), 0.0)
    t = np.linspace(0.05, 3.95, 40)
    h = 1e-6
    fd = (plan.value(t + h) - plan.value(t - h)) / (2 * h)
    npt.assert_allclose(plan.velocity(t), fd, atol=1e-8)
    # Every point of the plan lies on the segment from s(0) to s*_final.
    u = (plan.value(t) - S0) @ (S_FINAL - S0) / np.sum((S_FINAL - S0) ** 2)
    npt.assert_allclose(plan.value(t), S0 + np.outer(u, S_FINAL - S0), atol=1e-15)
    assert np.all(np.diff(u) > 0)


def test_smooth_profiles_start_and_stop_at_rest():
    for profile in ("cubic", "min_jerk"):
        plan = plan_feature_trajectory(S0, S_FINAL, 2.0, profile=profile)
        npt.assert_allclose(plan.velocity(np.array([0.0, 2.0])), 0.0, atol=1e-15)
    plan = plan_feature_trajectory(S0, S_FINAL, 2.0, profile="min_jerk")
    h = 1e-5  # zero acceleration at the ends too
    npt.assert_allclose((plan.velocity(h) - plan.velocity(0.0)) / h, 0.0, atol=1e-3)
    # The min-jerk peak speed is 15/8 of the mean speed, at T/2.
    peak = np.linalg.norm(plan.velocity(1.0))
    assert peak == pytest.approx(15 / 8 * np.linalg.norm(S_FINAL - S0) / 2.0)


def test_bad_plans():
    with pytest.raises(ValueError):
        plan_feature_trajectory(S0, S_FINAL[:6], 1.0)
    with pytest.raises(ValueError):
        plan_feature_trajectory(S0, S_FINAL, 0.0)
    for duration in (np.inf, np.nan, -1.0):  # inf would hold s* at s(0) for ever
        with pytest.raises(ValueError, match="duration"):
            plan_feature_trajectory(S0, S_FINAL, duration)
    with pytest.raises(ValueError, match="profile"):
        plan_feature_trajectory(S0, S_FINAL, 1.0, profile="bang_bang")


def test_tracking_law_closed_form():
    s, Z = project_points(X_CO_INITIAL, SQUARE)
    L_pinv, _, _ = pseudo_inverse(point_interaction_matrix(s, Z))
    e = s - S_FINAL
    s_dot = np.linspace(-0.1, 0.1, 8)
    npt.assert_allclose(tracking_velocity(L_pinv, e, s_dot, GAIN),
                        -GAIN * L_pinv @ e + L_pinv @ s_dot, atol=1e-15)
    npt.assert_allclose(tracking_velocity(L_pinv, e, s_dot, GAIN, feed_forward=False),
                        -GAIN * L_pinv @ e, atol=1e-15)


def _track(plan, steps, feed_forward):
    X_WO, X_WC = X_CO_INITIAL, np.eye(4)
    tracking, image = [], []
    for k in range(steps):
        s, Z = project_points(inverse_pose(X_WC) @ X_WO, SQUARE)
        s_star, s_star_dot = plan.evaluate(k * PERIOD)
        L_pinv, _, _ = pseudo_inverse(point_interaction_matrix(s, Z))
        v_c = tracking_velocity(L_pinv, s - s_star, s_star_dot, GAIN,
                                feed_forward=feed_forward)
        tracking.append(np.linalg.norm(s - s_star))
        image.append(s)
        X_WC = X_WC @ se3_exp(v_c, PERIOD)
    return np.array(tracking), np.array(image)


def test_feed_forward_keeps_the_tracking_error_small():
    plan = plan_feature_trajectory(S0, S_FINAL, 4.0, profile="min_jerk")
    steps = 200  # 8 s: the 4 s plan, then 4 s holding s*_final
    with_ff, image = _track(plan, steps, True)
    without, image_without = _track(plan, steps, False)
    length = np.linalg.norm(S_FINAL - S0)
    # Measured max ‖s − s*(t)‖: 3.2e-3 with the feed-forward, 0.25 without (78×);
    # the rest is the period (1.8e-3 at Δt/4) and the straight lines' not being
    # a rigid motion's image (k = 8 > 6).
    assert with_ff[0] == 0.0 and without[0] == 0.0
    assert with_ff.max() < 1e-2 * length
    assert without.max() > 0.3 * length
    assert without.max() > 30 * with_ff.max()
    assert with_ff[-1] < 1e-3 and with_ff[-1] < 0.05 * without[-1]
    # The image path follows the plan, in space and in time: each point stays
    # near its planned position s*_i(t) (measured at most 1.1 % of its path
    # length with the feed-forward, 54 % without) and so near its straight
    # segment (at most 1.0 %; plain IBVS with the current L̂ also moves on
    # near-straight lines, it is the timing that it misses).
    planned = plan.value(np.arange(steps) * PERIOD).reshape(steps, 4, 2)
    pts, start, end = image.reshape(steps, 4, 2), S0.reshape(4, 2), S_FINAL.reshape(4, 2)
    pts_without = image_without.reshape(steps, 4, 2)
    for i in range(4):
        length_i = np.linalg.norm(end[i] - start[i])
        assert np.linalg.norm(pts[:, i] - planned[:, i], axis=1).max() < 0.02 * length_i
        assert np.linalg.norm(pts_without[:, i] - planned[:, i], axis=1).max() > 0.4 * length_i
        d = (end[i] - start[i]) / length_i
        r = pts[:, i] - start[i]
        assert np.abs(r[:, 0] * d[1] - r[:, 1] * d[0]).max() < 0.015 * length_i
