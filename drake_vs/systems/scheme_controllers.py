"""Controllers whose law is not v = −λ L̂⁺ e: the partitioned law (34.4.2) and the
IBVS/PBVS switching scheme (34.5.2), sampled periodically like
VisualServoController, with the same camera_twist / error / status / gain
outputs; λ may be an AdaptiveGain as there."""

import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_vs.checks import check_non_negative, check_positive
from drake_vs.control.law import check_gain, gain_value
from drake_vs.control.partitioned import longest_segment_pair, partitioned_velocity
from drake_vs.control.status import ServoStatus
from drake_vs.control.switching import ServoLaw, SwitchingState, switching_step
from drake_vs.features.points import point_interaction_matrix
from drake_vs.interaction.analytic import PointInteractionEstimator
from drake_vs.systems._ports import rigid_transform_value

_NOT_FINITE = (FloatingPointError, ValueError, np.linalg.LinAlgError)


class _PointServo(LeafSystem):
    """The shared shell: image points and their depths in, a held twist out, and
    the λ that made it (``_Law`` returns both)."""

    def __init__(self, desired_features, gain, period, convergence_threshold):
        super().__init__()
        self._gain = check_gain("gain", gain)
        self._s_star = np.asarray(desired_features, dtype=float).reshape(-1)
        k = self._s_star.size
        if k < 6 or k % 2:
            raise ValueError(f"desired_features must hold ≥ 3 points (x, y), got {k} values")
        self._k, self._n = k, k // 2
        self._period = check_positive(f"{type(self).__name__} period", period)
        self._threshold = check_non_negative("convergence_threshold",
                                             convergence_threshold)
        self._s_port = self.DeclareVectorInputPort("features", k)
        self._Z_port = self.DeclareVectorInputPort("depths", self._n)
        self._visibility_port = self.DeclareVectorInputPort("visibility", self._n)
        self._twist = self.DeclareDiscreteState(6)
        self._error = self.DeclareDiscreteState(k)
        self._status = self.DeclareDiscreteState(BasicVector([float(ServoStatus.OK)]))
        self._gain_used = self.DeclareDiscreteState(  # λ(e = 0) before a sample
            BasicVector([gain_value(self._gain, np.zeros(k))]))
        self.DeclareStateOutputPort("camera_twist", self._twist)
        self.DeclareStateOutputPort("error", self._error)
        self.DeclareStateOutputPort("status", self._status)
        self.DeclareStateOutputPort("gain", self._gain_used)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._Update)

    def _measurements(self, context):
        """(s, Z) or None when a point is lost or not finite."""
        s, Z = self._s_port.Eval(context), self._Z_port.Eval(context)
        visible = (self._visibility_port.Eval(context)
                   if self._visibility_port.HasValue(context) else np.ones(self._n))
        if not (np.min(visible) >= 0.5 and np.all(np.isfinite(s))
                and np.all(np.isfinite(Z)) and np.all(Z > 0)):
            return None
        return s, Z

    def _Update(self, context, state):
        measured = self._measurements(context)
        e = np.zeros(self._k)
        v, status = np.zeros(6), ServoStatus.FEATURES_LOST
        gain = None
        if measured is not None:
            s, Z = measured
            e = s - self._s_star
            try:
                with np.errstate(divide="raise", over="raise", invalid="raise"):
                    v, gain = self._Law(context, state, s, Z)
                status = (ServoStatus.CONVERGED if math.sqrt(e @ e) < self._threshold
                          else ServoStatus.OK)
            except _NOT_FINITE:
                v = None
            if v is None or not np.all(np.isfinite(v)):
                v, status = np.zeros(6), ServoStatus.SINGULAR
        state.get_mutable_vector(self._twist).SetFromVector(v)
        state.get_mutable_vector(self._error).SetFromVector(e)
        state.get_mutable_vector(self._status).SetAtIndex(0, float(status))
        state.get_mutable_vector(self._gain_used).SetAtIndex(
            0, gain_value(self._gain, e) if gain is None else gain)


class PartitionedController(_PointServo):
    """The partitioned law of 34.4.2 on image points.

    .. pydrake_system::

        name: PartitionedController
        input_ports:
        - features
        - depths
        - visibility (optional)
        output_ports:
        - camera_twist
        - error
        - status
        - gain

    ω_z = λ_ωz (α − α*) with α the angle of the segment joining two points (the
    longest one in the desired image), v_z = λ_vz ln(σ*/σ) with σ² the polygon's
    area, and v_xy = −L_xy⁺ [λ e + L_z (v_z, ω_z)], L the points' L_x at their
    depths (``control.partitioned``). Outputs, status codes and sampling as in
    VisualServoController; a degenerate polygon gives SINGULAR and a zero twist.

    Args:
        desired_features: (2n,) s*, n ≥ 3 points in polygon order.
        gain: λ > 0 or an AdaptiveGain, taken at e = s − s*.
        gain_vz, gain_wz: λ_vz, λ_ωz > 0.
        period: sampling period [s].
        convergence_threshold: ‖e‖ below which the status is CONVERGED.
    """

    def __init__(self, *, desired_features, gain, gain_vz, gain_wz, period,
                 convergence_threshold=0.0):
        super().__init__(desired_features, gain, period, convergence_threshold)
        self._gain_vz = check_positive("gain_vz", gain_vz)
        self._gain_wz = check_positive("gain_wz", gain_wz)
        self._pair = longest_segment_pair(self._s_star)

    def _Law(self, context, state, s, Z):
        command = partitioned_velocity(
            s, self._s_star, point_interaction_matrix(s, Z), gain=self._gain,
            gain_vz=self._gain_vz, gain_wz=self._gain_wz, pair=self._pair)
        return command.camera_twist, command.gain


class SwitchingController(_PointServo):
    """The switching scheme of 34.5.2: IBVS on the points, or PBVS (ᶜt_o, θu) on
    the estimated pose, by the Lyapunov thresholds γ_P and γ_I.

    .. pydrake_system::

        name: SwitchingController
        input_ports:
        - features
        - depths
        - X_CO
        - visibility (optional)
        output_ports:
        - camera_twist
        - error
        - status
        - gain
        - active_law

    While IBVS runs it switches to PBVS when L_P = ½‖e_P‖² exceeds γ_P; while
    PBVS runs, back to IBVS when L_I = ½‖s − s*‖² exceeds γ_I
    (``control.switching``). ``active_law`` holds the ServoLaw applied (IBVS 0,
    PBVS 1); ``error`` is always the image error s − s*. ``X_CO`` is the target
    pose, measured or estimated; IBVS uses the L̂ of ``interaction``.

    Args:
        desired_features: (2n,) s*.
        desired_depths: (n,) Z* (for L̂ = desired or mean).
        X_CdO: (4, 4) or RigidTransform, the desired pose of the target.
        gain: λ of both laws (> 0), or an AdaptiveGain taken at the active law's
            error (``gain`` then shows λ(‖e_P‖∞) while PBVS runs).
        gamma_I, gamma_P: the thresholds (> 0).
        period: sampling period [s].
        interaction: current | desired | mean.
        convergence_threshold: ‖s − s*‖ below which the status is CONVERGED.
    """

    def __init__(self, *, desired_features, desired_depths, X_CdO, gain, gamma_I,
                 gamma_P, period, interaction="current", convergence_threshold=0.0):
        super().__init__(desired_features, gain, period, convergence_threshold)
        self._gamma_I = check_positive("gamma_I", gamma_I)
        self._gamma_P = check_positive("gamma_P", gamma_P)
        self._X_CdO = X_CdO.GetAsMatrix4() if hasattr(X_CdO, "GetAsMatrix4") \
            else np.asarray(X_CdO, dtype=float)
        self._estimator = PointInteractionEstimator(
            interaction, self._s_star, np.asarray(desired_depths, dtype=float))
        self._X_CO_port = self.DeclareAbstractInputPort("X_CO", rigid_transform_value())
        self._law = self.DeclareDiscreteState(
            BasicVector([float(ServoLaw.IBVS), 0.0]))  # law, switch count
        self.DeclareVectorOutputPort("active_law", 1, self._CalcLaw,
                                     prerequisites_of_calc={self.xd_ticket()})

    def _Law(self, context, state, s, Z):
        law, count = context.get_discrete_state(self._law).get_value()
        v, new = switching_step(
            SwitchingState(ServoLaw(int(law)), int(count)), s=s, s_star=self._s_star,
            L_ibvs=self._estimator(s, Z),
            X_CO=self._X_CO_port.Eval(context).GetAsMatrix4(), X_CdO=self._X_CdO,
            gain=self._gain, gamma_I=self._gamma_I, gamma_P=self._gamma_P)
        state.get_mutable_vector(self._law).SetFromVector(
            [float(new.law), float(new.switch_count)])
        return v, new.gain

    def _CalcLaw(self, context, output):
        output.SetAtIndex(0, context.get_discrete_state(self._law).GetAtIndex(0))
