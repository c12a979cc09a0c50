"""L̂ and L̂⁺ estimated numerically from observed motions (34.2.9): batch probing
(34.18) or Broyden updates, for L̂_s (camera twists) or Ĵ_s (joint velocities)."""

import math

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem

from drake_vs.checks import check_choice, check_integer, check_positive, check_shape
from drake_vs.control.diagnostics import condition_number
from drake_vs.control.law import DEFAULT_RCOND, pseudo_inverse
from drake_vs.interaction.numerical import (batch_interaction, broyden_settings,
                                            broyden_update, probe_twists)
from drake_vs.systems._ports import PackedLayout, export_split

__all__ = ["ESTIMATION_MODES", "NumericalInteractionEstimator"]

ESTIMATION_MODES = ("batch", "broyden")


def _out_and_back(A):
    """The probing sequence: each column a_j of A, then −a_j back to the start pose
    (2N motions); the outward motions are the even ones."""
    return np.stack([A, -A], axis=-1).reshape(A.shape[0], 2 * A.shape[1])


class _Estimate(LeafSystem):
    """The discrete L̂; its outputs packed, the Diagram names them."""

    def __init__(self, *, period, k, n, probes, broyden, alpha, min_motion, L_initial,
                 rcond, estimate_layout, probe_layout):
        super().__init__()
        self._period, self._k, self._n = period, k, n
        self._broyden, self._alpha, self._min_motion = broyden, alpha, min_motion
        self._rcond = rcond
        self._estimate_layout, self._probe_layout = estimate_layout, probe_layout
        num_columns = 0 if probes is None else probes.shape[1]
        self._sequence = None if probes is None else _out_and_back(probes)
        self.probing_periods = 2 * num_columns
        self._s_port = self.DeclareVectorInputPort("features", k)
        self._motion_port = self.DeclareVectorInputPort("applied_twist", n)
        self._L_index = self.DeclareDiscreteState(L_initial.ravel())
        self._previous_index = self.DeclareDiscreteState(k)  # The reference sample.
        self._accumulated_index = self.DeclareDiscreteState(n)  # Motion since it.
        self._step_index = self.DeclareDiscreteState(1)  # Updates done so far.
        self._A_index = self.DeclareDiscreteState(max(1, n * num_columns))
        self._B_index = self.DeclareDiscreteState(max(1, k * num_columns))
        self.DeclareVectorOutputPort(
            "estimate", estimate_layout.size, self._CalcEstimate,
            prerequisites_of_calc={self.xd_ticket(), self._s_port.ticket()})
        # From the state alone: the probe drives the robot whose motion is measured.
        self.DeclareVectorOutputPort("probe", probe_layout.size, self._CalcProbe,
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._Update)

    def _step(self, context):
        return int(context.get_discrete_state(self._step_index).GetAtIndex(0))

    def _CalcEstimate(self, context, output):
        s = self._s_port.Eval(context)
        L = context.get_discrete_state(self._L_index).value().reshape(self._k, self._n)
        if math.isfinite(s @ s):
            L_pinv, rank, sv = pseudo_inverse(L, self._rcond)
            self._estimate_layout.write(
                output, interaction_matrix_pinv=L_pinv.ravel(),
                condition_number=(condition_number(sv, rank),), rank=(rank,),
                interaction_matrix=L.ravel())
        else:  # Not measured now: say so, with zeros rather than NaN.
            zeros = np.zeros(self._k * self._n)
            self._estimate_layout.write(output, interaction_matrix_pinv=zeros,
                                        condition_number=(math.inf,), rank=(0,),
                                        interaction_matrix=zeros)

    def _CalcProbe(self, context, output):
        step = self._step(context)
        probing = step <= self.probing_periods and self.probing_periods > 0
        # After update j the motion j of the sequence is held (steps 1 … P).
        motion = (self._sequence[:, step - 1] / self._period if 1 <= step and probing
                  else np.zeros(self._n))
        self._probe_layout.write(output, probe_twist=motion, probing=(float(probing),))

    def _Update(self, context, discrete_state):
        step = self._step(context)
        s = self._s_port.Eval(context)
        # The motion over the last period: a twist held for it, or q̇ held for it.
        motion = self._period * self._motion_port.Eval(context)
        previous = context.get_discrete_state(self._previous_index).value()
        if self.probing_periods and step <= self.probing_periods:
            if step >= 1 and (step - 1) % 2 == 0:  # An outward probe just ended.
                column = (step - 1) // 2
                A = discrete_state.get_mutable_vector(self._A_index).get_mutable_value()
                B = discrete_state.get_mutable_vector(self._B_index).get_mutable_value()
                A.reshape(self._n, -1)[:, column] = motion
                B.reshape(self._k, -1)[:, column] = s - previous
            if step == self.probing_periods:
                self._FinishProbing(discrete_state)
        elif self._broyden and step >= 1:
            # The motion since the reference sample, accumulated until it reaches
            # min_motion: small motions add up rather than being dropped, so that
            # Δs outgrows the features' noise before it updates L̂.
            motion = motion + context.get_discrete_state(self._accumulated_index).value()
            if math.isfinite(motion @ motion) and np.linalg.norm(motion) < self._min_motion:
                discrete_state.get_mutable_vector(self._accumulated_index).SetFromVector(
                    motion)
                discrete_state.get_mutable_vector(self._step_index).SetAtIndex(
                    0, step + 1.0)
                return  # The reference sample stays.
            L = context.get_discrete_state(self._L_index).value().reshape(self._k, self._n)
            L_new, updated = broyden_update(L, s - previous, motion, self._alpha)
            if updated:
                discrete_state.get_mutable_vector(self._L_index).SetFromVector(
                    L_new.ravel())
        discrete_state.get_mutable_vector(self._accumulated_index).SetFromVector(
            np.zeros(self._n))
        discrete_state.get_mutable_vector(self._previous_index).SetFromVector(s)
        discrete_state.get_mutable_vector(self._step_index).SetAtIndex(0, step + 1.0)

    def _FinishProbing(self, discrete_state):
        """L̂ = B A⁺ (34.18) over the outward probes; the ± pairs of a symmetric
        pattern become central differences. Kept zero if a sample was not finite."""
        A = discrete_state.get_vector(self._A_index).value().reshape(self._n, -1)
        B = discrete_state.get_vector(self._B_index).value().reshape(self._k, -1)
        if math.isfinite(A.sum() + B.sum()):
            L = batch_interaction(A, B, rcond=self._rcond)
            discrete_state.get_mutable_vector(self._L_index).SetFromVector(L.ravel())


class NumericalInteractionEstimator(Diagram):
    """Estimates the interaction matrix numerically (34.2.9), in place of
    InteractionMatrixEstimator: no model, no depths, only observed motions.

    .. pydrake_system::

        name: NumericalInteractionEstimator
        input_ports:
        - features
        - applied_twist
        output_ports:
        - interaction_matrix_pinv
        - condition_number
        - rank
        - interaction_matrix
        - probe_twist
        - probing

    ``features`` s (k) is sampled every ``period``; ``applied_twist`` (n) is the
    motion actually applied over the last period: a camera twist v_c (n = 6, e.g.
    FreeFlyingCamera's ``applied_camera_twist``), or joint velocities q̇ (n joints)
    for the joint-space Ĵ_s of ṡ = J_s q̇ (end of 34.9). Each update takes
    Δs = s(t_k) − s(t_(k−1)) for the motion Δv = period · applied_twist.
    ``interaction_matrix`` is L̂ (k×n, row-major), ``interaction_matrix_pinv`` L̂⁺
    (n×k, row-major, singular values below ``rcond`` × σ_max dropped),
    ``condition_number`` σ_max/σ_min (inf when L̂ has lost rank, e.g. zero while
    probing, or when ``features`` is not finite: both matrices are then zero,
    never NaN) and ``rank`` the singular values kept. L̂ is the state of the last
    update.

    The probing sequence: for each column a_j of ``probe_twists(num_probes,
    amplitude, pattern)`` (+δd₁, −δd₁, +δd₂, … for "symmetric"; +δd_i for
    "one_sided"), ``probe_twist`` is a_j/period for one period, then −a_j/period
    for one period, back to the start pose. Every outward probe thus starts from
    the same pose, and the ± pairs give central differences (O(δ²), see
    drake_vs.interaction.numerical). It lasts ``probing_periods`` = 2 × the
    number of columns: 4N periods for "symmetric" (24 for the 6 axes), 2N for
    "one_sided". ``probe_twist`` is the probe over [t_(j−1), t_j) for j = 1 … P
    and zero from t_P on; ``probing`` is 1 over [0, t_P), 0 after. The update
    at t_P sets L̂ = B A⁺ (34.18) from the outward probes; add ``probe_twist`` to
    the robot's command (a controller fed L̂⁺ = 0 while probing commands zero).
    If a sample was not finite during probing, L̂ stays zero.

    Modes: "batch": probe, then hold L̂. "broyden": from the probing (or from
    ``initial_interaction``, without probing), update L̂ every period by
    L̂ ← L̂ + α (Δs − L̂Δv) Δvᵀ / (ΔvᵀΔv), Δv the motion since the last update
    and Δs the features' change over it: motions add up until ‖Δv‖ reaches
    ``min_motion`` (so that Δs outgrows the features' noise), and an update with a
    sample that is not finite is skipped.

    Args:
        period: the sampling period [s] (> 0), the robot's and the controller's.
        num_features: k.
        mode: "batch" or "broyden".
        motion_dim: n: 6 for a camera twist, the number of joints for Ĵ_s.
        pattern: "symmetric" or "one_sided".
        amplitude: δ, the norm of each probe motion (m or rad over one period).
        num_probes: N probe directions (default n: the n axes), see probe_twists.
        probe_directions: optional (N, n) probe directions.
        alpha: Broyden update speed, in (0, 1].
        min_motion: ‖Δv‖ that the motion since the last update must reach before
            the next (≥ 0; 0: every period).
        initial_interaction: optional (k, n) L̂ to start Broyden from (no probing).
        rcond: relative pseudo-inverse threshold.
    """

    def __init__(self, *, period, num_features, mode="batch", motion_dim=6,
                 pattern="symmetric", amplitude=1e-3, num_probes=None,
                 probe_directions=None, alpha=1.0, min_motion=0.0,
                 initial_interaction=None, rcond=DEFAULT_RCOND):
        super().__init__()
        period = check_positive("period", period)
        k = check_integer("num_features", num_features, minimum=1)
        n = check_integer("motion_dim", motion_dim, minimum=1)
        check_choice("mode", mode, ESTIMATION_MODES)
        alpha, min_motion = broyden_settings(alpha, min_motion)
        if initial_interaction is None:
            L_initial = np.zeros((k, n))
            probes = _probes(num_probes, amplitude, pattern, probe_directions, n)
        elif mode == "batch":
            raise ValueError("initial_interaction: only for mode 'broyden' (batch "
                             "mode estimates L̂ by probing)")
        else:
            L_initial = check_shape("initial_interaction", initial_interaction, (k, n))
            probes = None
        estimate_layout = PackedLayout([
            ("interaction_matrix_pinv", n * k), ("condition_number", 1), ("rank", 1),
            ("interaction_matrix", k * n)])
        probe_layout = PackedLayout([("probe_twist", n), ("probing", 1)])
        builder = DiagramBuilder()
        estimate = builder.AddNamedSystem("estimate", _Estimate(
            period=period, k=k, n=n, probes=probes, broyden=mode == "broyden",
            alpha=alpha, min_motion=min_motion, L_initial=L_initial,
            rcond=check_positive("rcond", rcond), estimate_layout=estimate_layout,
            probe_layout=probe_layout))
        self.probing_periods = estimate.probing_periods
        for name in ("features", "applied_twist"):
            builder.ExportInput(estimate.GetInputPort(name), name)
        export_split(builder, estimate.GetOutputPort("estimate"), estimate_layout)
        export_split(builder, estimate.GetOutputPort("probe"), probe_layout)
        builder.BuildInto(self)


def _probes(num_probes, amplitude, pattern, directions, n):
    """probe_twists, its refusals named by this system's argument names."""
    if directions is None and num_probes is None:
        num_probes = n  # The n axes.
    try:
        return probe_twists(num_probes, amplitude, pattern, directions=directions,
                            dimension=n)
    except ValueError as error:
        message = str(error)
        for theirs, ours in (("directions", "probe_directions"), ("dimension", "motion_dim")):
            if message.startswith(theirs):
                message = ours + message[len(theirs):]
        raise ValueError(message) from None
