"""The typed data between a loop's sensor, scheme and robot: the goal a scheme
servoes to, the sensor's measurement ports, and the ports a scheme adds."""

import dataclasses

import numpy as np
from pydrake.math import RigidTransform

from drake_vs.features.points import project_points

__all__ = ["Goal", "Measurements", "SchemePorts"]


@dataclasses.dataclass(frozen=True)
class Goal:
    """What a scheme servoes to, computed once per run.

    Attributes:
        p_OP: (n, 3) the target's model points in its frame O (the disks' centres,
            the polygon's vertices, in order).
        s_star: (2n,) their desired normalised image points s* (x0, y0, x1, …),
            projected from the model or taught (detected in an image at the goal).
        Z_star: (n,) their desired depths Z* [m].
        X_CdO: the desired target pose in the camera frame, ᶜ*M_o, as the
            pose-based schemes see it (the model's, or estimated from the taught
            image).
        s_initial: (2n,) the image points at the start (a planned s*(t) starts
            there).
        Z_initial: (n,) their depths at the start.
    """

    p_OP: np.ndarray
    s_star: np.ndarray
    Z_star: np.ndarray
    X_CdO: RigidTransform
    s_initial: np.ndarray
    Z_initial: np.ndarray

    @staticmethod
    def FromModel(p_OP, X_CdO, X_CO_initial):
        """The goal of a target model seen at X_CdO, started from X_CO_initial."""
        s_star, Z_star = project_points(X_CdO.GetAsMatrix4(), p_OP)
        s_initial, Z_initial = project_points(X_CO_initial.GetAsMatrix4(), p_OP)
        return Goal(p_OP=np.asarray(p_OP, dtype=float), s_star=s_star, Z_star=Z_star,
                    X_CdO=X_CdO, s_initial=s_initial, Z_initial=Z_initial)

    @property
    def num_points(self):
        return len(self.p_OP)


@dataclasses.dataclass
class Measurements:
    """The output ports a sensor adds: what every scheme may read.

    Attributes:
        features: (2n,) the target points' normalised image coordinates.
        depths: (n,) their depths [m] (exact, or from a depth image).
        visibility: (n,) 1 where a point is seen, 0 where lost.
        X_CO: the target pose in the camera frame (abstract RigidTransform), where
            the sensor measures it (the projector's ground truth); None where a
            pose-based scheme must estimate it from the image points (PnP).
        image: the color image, where the sensor renders one; else None.
    """

    features: object
    depths: object
    visibility: object
    X_CO: object = None
    image: object = None


@dataclasses.dataclass
class SchemePorts:
    """The output ports a scheme adds: what every law reads.

    Attributes:
        features: s (k).
        desired_features: s* (k), constant or planned s*(t); angles already
            unwrapped to within π of s, so that ``error`` is s − s*.
        error: e = s − s* (k), continuous (not sampled).
        interaction_matrix: L̂ (k×6, row-major, (v, ω) columns), or None for a
            scheme with a law of its own.
        interaction_matrix_pinv: L̂⁺ (6×k, row-major), or None likewise.
        condition_number: cond(L̂) (1), or None likewise.
        visibility: flags (any 0 = lost) the law must honour: the sensor's, or
            an estimator's ``valid``.
        error_time_derivative: ∂ê/∂t (k) feed-forward, or None.
        controller: a system already wired that outputs ``camera_twist``,
            ``error`` and ``status`` (a scheme with a law of its own), or None for
            the standard law v = −λ L̂⁺ e.
        extra_outputs: further named ports for the trace (e.g. ``active_law``).
        convergence_start_time: no CONVERGED before it [s] (planned s*(t)).
        true_interaction_matrix: L_e at the current measurements (k×6), for the
            stability margins of (34.13), (34.14); None where the scheme has no
            L̂ or no analytic L_e (a pose-based scheme).
        probe_twist: for an L̂ learned from motion (34.2.9), the probing twist
            to add to the law's (6), else None; motion_input: its estimator's
            input of the motion the robot applied, to connect to the robot.
        commanded_twist: the twist the robot is sent (the law's plus the
            probes), set by AddServoScheme.
    """

    features: object
    desired_features: object
    error: object
    visibility: object
    interaction_matrix: object = None
    interaction_matrix_pinv: object = None
    condition_number: object = None
    error_time_derivative: object = None
    controller: object = None
    extra_outputs: dict = dataclasses.field(default_factory=dict)
    convergence_start_time: float = 0.0
    true_interaction_matrix: object = None
    probe_twist: object = None
    motion_input: object = None
    commanded_twist: object = None
