"""Tests of drake_vs.control.switching: the IBVS/PBVS switching scheme of 34.5.2,
and, for contrast, plain IBVS at the 160° rotation of Fig. 34.14."""

import math

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.control import pseudo_inverse, servo_velocity
from drake_vs.control.switching import (
    ServoLaw,
    SwitchingState,
    lyapunov_functions,
    next_law,
    switching_step,
)
from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.spatial import homogeneous, inverse_pose, rotation_from_theta_u, se3_exp
from fixtures_geometry import GAIN, PERIOD, SQUARE, X_CdO, rot_z

X_CdO_OFFSET = homogeneous(rotation_from_theta_u([0.1, -0.05, 0.0]), [0.03, -0.02, 0.6])
ROT_160 = rot_z(160)
# L_P at the start is θ²/2 = 3.90 (no translation error): γ_P above it lets IBVS
# run first; its retreat along the optical axis pushes L_P past γ_P.
GAMMA_P = 4.0
GAMMA_I = 1.0


def _ibvs(s, s_star, Z):
    L_pinv, _, _ = pseudo_inverse(point_interaction_matrix(s, Z))
    return servo_velocity(L_pinv, s - s_star, GAIN)


def _pbvs_34_23(X_CO, X_CdO):
    """(34.23) written out: v = −λ((ᶜ*t_o − ᶜt_o) + [ᶜt_o]× θu), ω = −λ θu."""
    R = (X_CdO @ np.linalg.inv(X_CO))[:3, :3]
    theta = math.acos(np.clip((np.trace(R) - 1) / 2, -1, 1))
    a = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    tu = theta * a / (2 * math.sin(theta))
    t, t_star = X_CO[:3, 3], X_CdO[:3, 3]
    return np.concatenate([-GAIN * ((t_star - t) + np.cross(t, tu)), -GAIN * tu])


def _run_switching(X_CdO_case, steps, gamma_I=GAMMA_I, gamma_P=GAMMA_P):
    s_star, _ = project_points(X_CdO_case, SQUARE)
    X_WO, X_WC, state = ROT_160 @ X_CdO_case, np.eye(4), SwitchingState()
    laws, depths, errors = [], [], []
    for _ in range(steps):
        X_CO = inverse_pose(X_WC) @ X_WO
        s, Z = project_points(X_CO, SQUARE)
        v_c, state = switching_step(
            state, s=s, s_star=s_star, L_ibvs=point_interaction_matrix(s, Z),
            X_CO=X_CO, X_CdO=X_CdO_case, gain=GAIN, gamma_I=gamma_I, gamma_P=gamma_P)
        laws.append(state.law)
        depths.append(Z)
        errors.append(np.linalg.norm(s - s_star))
        X_WC = X_WC @ se3_exp(v_c, PERIOD)
    return np.array(laws), np.array(depths), np.array(errors), state


def test_transition_rule():
    # IBVS watches L_P against γ_P; PBVS watches L_I against γ_I; strict >.
    assert next_law(ServoLaw.IBVS, 100.0, 1.0, 2.0, 1.0) == ServoLaw.IBVS
    assert next_law(ServoLaw.IBVS, 0.0, 1.0 + 1e-12, 2.0, 1.0) == ServoLaw.PBVS
    assert next_law(ServoLaw.PBVS, 2.0, 100.0, 2.0, 1.0) == ServoLaw.PBVS
    assert next_law(ServoLaw.PBVS, 2.0 + 1e-12, 0.0, 2.0, 1.0) == ServoLaw.IBVS
    assert SwitchingState().law == ServoLaw.IBVS  # "begin by using the IBVS controller"


@pytest.mark.parametrize("law", [ServoLaw.IBVS, ServoLaw.PBVS])
def test_step_applies_the_selected_law(law):
    X_CO = homogeneous(rotation_from_theta_u([0.1, 0.2, 0.5]), [0.05, -0.05, 0.9])
    s, Z = project_points(X_CO, SQUARE)
    s_star, _ = project_points(X_CdO, SQUARE)
    L_I, L_P, _, _ = lyapunov_functions(s, s_star, X_CO, X_CdO)
    e_P = np.concatenate([X_CO[:3, 3] - X_CdO[:3, 3], _pbvs_34_23(X_CO, X_CdO)[3:] / -GAIN])
    assert L_P == pytest.approx(0.5 * e_P @ e_P, rel=1e-12)
    assert L_I == pytest.approx(0.5 * np.sum((s - s_star) ** 2), rel=1e-12)
    kwargs = dict(s=s, s_star=s_star, L_ibvs=point_interaction_matrix(s, Z), X_CO=X_CO,
                  X_CdO=X_CdO, gain=GAIN)
    expected = {ServoLaw.IBVS: _ibvs(s, s_star, Z), ServoLaw.PBVS: _pbvs_34_23(X_CO, X_CdO)}
    other = ServoLaw(1 - law)
    # Thresholds that keep the current law: it is applied, nothing switches.
    v, new = switching_step(SwitchingState(law, 3), gamma_I=math.inf, gamma_P=math.inf,
                            **kwargs)
    assert new.law == law and new.switch_count == 3
    npt.assert_allclose(v, expected[law], atol=1e-12)
    # The watched function just above its threshold: switch, and apply the new law now.
    v, new = switching_step(SwitchingState(law, 3), gamma_I=L_I * (1 - 1e-9),
                            gamma_P=L_P * (1 - 1e-9), **kwargs)
    assert new.law == other and new.switch_count == 4
    npt.assert_allclose(v, expected[other], atol=1e-12)
    assert new.lyapunov_ibvs == pytest.approx(L_I) and new.lyapunov_pbvs == pytest.approx(L_P)


def test_plain_ibvs_retreats_at_160_degrees():
    s_star, Z_star = project_points(X_CdO, SQUARE)
    X_WO, X_WC, depths = ROT_160 @ X_CdO, np.eye(4), []
    for _ in range(200):
        s, Z = project_points(inverse_pose(X_WC) @ X_WO, SQUARE)
        depths.append(Z)
        X_WC = X_WC @ se3_exp(_ibvs(s, s_star, Z), PERIOD)
    # Measured max Z/Z* = 6.02 (at step 36); it comes back later (converges by
    # step 442), the motion of Fig. 34.5's green case amplified.
    assert np.max(depths) / Z_star[0] > 4.0


@pytest.mark.parametrize("X_CdO_case", [X_CdO, X_CdO_OFFSET])
def test_switching_converges_at_160_degrees(X_CdO_case):
    laws, depths, errors, state = _run_switching(X_CdO_case, 700)
    _, Z_star = project_points(X_CdO_case, SQUARE)
    # It starts in IBVS, and switches once to PBVS as the camera retreats
    # (measured: at step 23 centred, 27 offset), then stays there (L_I < γ_I).
    assert laws[0] == ServoLaw.IBVS
    switches = np.flatnonzero(np.diff(laws)) + 1
    assert state.switch_count == len(switches) >= 1
    assert laws[switches[0]] == ServoLaw.PBVS and 10 < switches[0] < 40
    assert laws[-1] == ServoLaw.PBVS
    assert errors[-1] < 1e-4  # measured 1.9e-7 / 3.0e-7
    ratio = depths / Z_star
    assert ratio.min() > 0.9
    # The retreat is cut short: measured max Z/Z* 3.05 / 3.97, against 6.0 for IBVS.
    assert ratio.max() < 4.5
    assert np.all(ratio[switches[0] + 1:].max(axis=1) <= ratio[switches[0]].max() + 1e-9)


def test_gamma_p_out_of_reach_is_plain_ibvs():
    laws, depths, _, state = _run_switching(X_CdO, 60, gamma_P=1e9)
    assert state.switch_count == 0 and np.all(laws == ServoLaw.IBVS)
    assert depths.max() / 0.75 > 4.0


def test_low_gamma_i_switches_back_to_ibvs():
    # With γ_I below L_I at the switch, PBVS hands back to IBVS at once, which
    # retreats again: the thresholds, not the laws, decide.
    laws, _, _, state = _run_switching(X_CdO, 40, gamma_I=1e-3)
    assert state.switch_count >= 2
    assert ServoLaw.IBVS in laws[np.argmax(laws == ServoLaw.PBVS):]
