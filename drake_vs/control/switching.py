"""Switching between IBVS and PBVS (34.5.2, after [51]): a two-state machine.

The chapter's rule, read literally:

* The system begins with the IBVS controller.
* While IBVS is active, watch the *PBVS* Lyapunov function
  L_P = ½‖e_P‖², e_P = (ᶜt_o − ᶜ*t_o, θu); if it exceeds γ_P, switch to PBVS.
* While PBVS is active, watch the *IBVS* Lyapunov function L_I = ½‖e_I‖²,
  e_I = s − s* (the image points); if it exceeds γ_I, switch to IBVS.

"When the Lyapunov function for a particular controller exceeds a threshold,
that controller is invoked, which in turn reduces the value of the corresponding
Lyapunov function." So γ_P guards the PBVS function and γ_I the IBVS one. The
comparison is strict (L > γ), made once per step on the current sample, and the
newly selected law is applied in that same step; at most one switch per step.
Since L_P mixes m² and rad², γ_P is scenario-dependent: a pure rotation of θ
about the optical axis starts IBVS with L_P = θ²/2, so γ_P must lie above that
for IBVS to run first (as in Fig. 34.14); PBVS then takes over once IBVS's
retreat along the optical axis has grown L_P past γ_P. Thresholds that both
trip at once make the scheme chatter; nothing here prevents that.

PBVS is the ᶜt_o scheme of (34.22)–(34.23) (``pose_feature_cto``), whose error is
e_P; IBVS is v_c = −λ L̂⁺ e_I with whatever L̂ the caller passes.

``switching_step`` is a pure function of (state, measurements): a Drake system
holds ``SwitchingState`` (e.g. as discrete state (law, switch_count)).
"""

import enum
import math
import typing

import numpy as np

from drake_vs.control.law import gain_value, pseudo_inverse, servo_velocity
from drake_vs.features.pose import pose_feature_cto


class ServoLaw(enum.IntEnum):
    """The active law of the switching scheme."""

    IBVS = 0
    PBVS = 1


class SwitchingState(typing.NamedTuple):
    """The switching controller's state, and what its last step saw.

    Attributes:
        law: the active ServoLaw (the one applied at the last step).
        switch_count: how many switches so far.
        lyapunov_ibvs: L_I = ½‖s − s*‖² at the last step (NaN before any).
        lyapunov_pbvs: L_P = ½‖e_P‖² at the last step (NaN before any).
        gain: the λ applied at the last step (NaN before any).
    """

    law: ServoLaw = ServoLaw.IBVS
    switch_count: int = 0
    lyapunov_ibvs: float = math.nan
    lyapunov_pbvs: float = math.nan
    gain: float = math.nan


def lyapunov_functions(s, s_star, X_CO, X_CdO):
    """(L_I, L_P, e_I, PBVS FeatureSet): the two Lyapunov functions of 34.5.2."""
    e_I = np.asarray(s, dtype=float) - np.asarray(s_star, dtype=float)
    pbvs = pose_feature_cto(X_CO, X_CdO)
    e_P = pbvs.error
    return 0.5 * float(e_I @ e_I), 0.5 * float(e_P @ e_P), e_I, pbvs


def next_law(law, lyapunov_ibvs, lyapunov_pbvs, gamma_I, gamma_P):
    """The transition rule alone: IBVS → PBVS when L_P > γ_P; PBVS → IBVS when
    L_I > γ_I; otherwise stay."""
    if law == ServoLaw.IBVS and lyapunov_pbvs > gamma_P:
        return ServoLaw.PBVS
    if law == ServoLaw.PBVS and lyapunov_ibvs > gamma_I:
        return ServoLaw.IBVS
    return ServoLaw(law)


def switching_step(state, *, s, s_star, L_ibvs, X_CO, X_CdO, gain, gamma_I,
                   gamma_P):
    """One step of the switched IBVS/PBVS controller.

    Args:
        state: SwitchingState (``SwitchingState()`` to start, in IBVS).
        s, s_star: (k,) current and desired image features (IBVS).
        L_ibvs: (k, 6) the L̂ the IBVS law uses (current, desired, mean, …).
        X_CO, X_CdO: (4, 4) estimated current and desired object poses (PBVS).
        gain: λ of both laws: a number, or an AdaptiveGain taken at the active
            law's error (e_I or e_P).
        gamma_I: threshold on L_I, checked while PBVS is active.
        gamma_P: threshold on L_P, checked while IBVS is active.

    Returns:
        (v_c, new_state): the twist of the law now active (new_state.law).
    """
    L_I, L_P, e_I, pbvs = lyapunov_functions(s, s_star, X_CO, X_CdO)
    law = next_law(state.law, L_I, L_P, gamma_I, gamma_P)
    L, e = (L_ibvs, e_I) if law == ServoLaw.IBVS else (pbvs.L, pbvs.error)
    gain = gain_value(gain, e)
    v_c = servo_velocity(pseudo_inverse(L)[0], e, gain)
    new_state = SwitchingState(
        law, state.switch_count + int(law != state.law), L_I, L_P, gain)
    return v_c, new_state
