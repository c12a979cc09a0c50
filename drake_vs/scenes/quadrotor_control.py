"""The quadrotor's inner loop (Handbook 34.10): track a commanded velocity
(v_x, v_y, v_z, yaw rate) in the world with an LQR about hover (layer 4).

Design: Drake's ``LinearQuadraticRegulator`` linearises the camera-free
dynamics (``MakeQuadrotorDynamics``: plant + propellers, 12 states) at hover,
x0 = [0, 0, 0, p0, 0, 0] with u0 = m g / (4 kF) on each rotor (an equilibrium:
the state derivative vanishes there), and gives u = u0 − K (x − x0), K 4 × 12.

Velocity reference → desired state: the controller integrates the command into a
position and yaw reference, (p_r, ψ_r) = ∫ (v_ref, ψ̇_ref) dt, and regulates the
full state to x_d = [0, 0, ψ_r, p_r, 0, 0, ψ̇_ref, v_ref]. Why not regulate the
velocity errors alone: with the position states dropped, nothing holds the
vehicle where it is; a zero command (the visual loop at its goal) would leave it
drifting under any disturbance or model error, while here it holds p_r. The
velocity error still feeds through K directly, so a constant command is tracked
with no steady error (p_r ramps and the vehicle follows it). The position error
is clipped to ``max_position_error`` (a leash), so a command the vehicle cannot
follow (thrust at its limit) does not wind up a large catch-up.

Yaw: the hover dynamics do not depend on the yaw, so the errors are expressed in
the frame of the current heading (rotated by Rz(−ψ)) before K is applied: the same
K then holds at any heading (without this, a turn of 90° would leave world-x
position errors mapped to the wrong tilt). The yaw error is wrapped to (−π, π].

The thrust the controller asks for may leave [0, max_thrust]; the quadrotor's
command path clips it (``drake_vs.scenes.quadrotor``).
"""

import numpy as np
from pydrake.math import RollPitchYaw
from pydrake.systems.controllers import LinearQuadraticRegulator
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_vs.checks import check_positive, check_shape
from drake_vs.scenes.quadrotor import MakeQuadrotorDynamics, hover_thrust

__all__ = [
    "DEFAULT_Q",
    "DEFAULT_R",
    "AddQuadrotorVelocityController",
    "QuadrotorVelocityController",
    "hover_lqr",
]

# Default LQR weights on [rpy, p, ω, v] and on the four rotor commands.
DEFAULT_Q = (10.0,) * 6 + (1.0,) * 6
DEFAULT_R = (1.0,) * 4


def hover_lqr(params, *, Q=DEFAULT_Q, R=DEFAULT_R, position=(0.0, 0.0, 0.0)):
    """The LQR gain about level hover at ``position`` (yaw 0).

    Args:
        params: QuadrotorParams.
        Q: the 12 diagonal state weights on [rpy, p, ω_W, v_W].
        R: the 4 diagonal input weights.
        position: the hover point [m] (the dynamics do not depend on it).

    Returns:
        (K, u0): the (4, 12) gain and the (4,) hover command.

    Raises:
        ValueError: weights of the wrong size or not positive.
    """
    Q = check_shape("Q", Q, (12,))
    R = check_shape("R", R, (4,))
    if np.any(Q < 0) or np.any(R <= 0):
        raise ValueError("Q: must be ≥ 0 and R > 0")
    dynamics, _ = MakeQuadrotorDynamics(params)
    context = dynamics.CreateDefaultContext()
    u0 = np.full(4, hover_thrust(params))
    dynamics.get_input_port().FixValue(context, u0)
    context.SetContinuousState(np.concatenate(
        [np.zeros(3), check_shape("position", position, (3,)), np.zeros(6)]))
    lqr = LinearQuadraticRegulator(
        dynamics, context, np.diag(Q), np.diag(R),
        input_port_index=dynamics.GetInputPort("u").get_index())
    return -lqr.D(), np.asarray(lqr.y0()).reshape(-1)


class QuadrotorVelocityController(LeafSystem):
    """.. pydrake_system::

        name: QuadrotorVelocityController
        input_ports:
        - state
        - velocity_reference
        output_ports:
        - rotor_command
        - reference

    ``state``: the quadrotor's 12 states [rpy, p, ω_W, v_W]. ``velocity_reference``:
    (v_x, v_y, v_z, ψ̇) in the world [m/s, rad/s]. ``rotor_command``: the four
    thrust commands u0 − K e. ``reference``: (p_r, ψ_r), its continuous state,
    with (ṗ_r, ψ̇_r) = velocity_reference.
    """

    def __init__(self, K, u0, *, reference_initial, max_position_error=0.5):
        super().__init__()
        self._K = check_shape("K", K, (4, 12))
        self._u0 = check_shape("u0", u0, (4,))
        self._max_error = check_positive("max_position_error", max_position_error,
                                         allow_inf=True)
        reference_initial = check_shape("reference_initial", reference_initial, (4,))
        self._state = self.DeclareVectorInputPort("state", 12)
        self._velocity = self.DeclareVectorInputPort("velocity_reference", 4)
        self.DeclareContinuousState(BasicVector(reference_initial))
        self.DeclareVectorOutputPort("rotor_command", 4, self._CalcCommand)
        self.DeclareVectorOutputPort(
            "reference", 4,
            lambda context, out: out.SetFromVector(
                context.get_continuous_state_vector().CopyToVector()),
            prerequisites_of_calc={self.xc_ticket()})

    def DoCalcTimeDerivatives(self, context, derivatives):
        derivatives.get_mutable_vector().SetFromVector(self._velocity.Eval(context))

    def error(self, context):
        """The 12 errors e (heading frame) that K acts on."""
        x = self._state.Eval(context)
        v_ref = self._velocity.Eval(context)
        reference = context.get_continuous_state_vector().CopyToVector()
        yaw = x[2]
        c, s = np.cos(yaw), np.sin(yaw)
        R_HW = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
        yaw_error = (yaw - reference[3] + np.pi) % (2 * np.pi) - np.pi
        p_error = R_HW @ (x[3:6] - reference[:3])
        norm = np.linalg.norm(p_error)
        if norm > self._max_error:
            p_error *= self._max_error / norm
        w_error = R_HW @ (x[6:9] - [0.0, 0.0, v_ref[3]])
        v_error = R_HW @ (x[9:12] - v_ref[:3])
        return np.concatenate([[x[0], x[1], yaw_error], p_error, w_error, v_error])

    def _CalcCommand(self, context, output):
        output.SetFromVector(self._u0 - self._K @ self.error(context))


def AddQuadrotorVelocityController(builder, quadrotor, params=None, *, Q=DEFAULT_Q,
                                   R=DEFAULT_R, reference_initial=None,
                                   max_position_error=0.5):
    """Adds the velocity-tracking LQR and wires it to the quadrotor.

    Args:
        builder: the DiagramBuilder holding ``quadrotor`` (from ``AddQuadrotor``).
        quadrotor: the Quadrotor.
        params: its QuadrotorParams (default: ``quadrotor.params``).
        Q, R: the LQR's diagonal weights (see ``hover_lqr``).
        reference_initial: (p_r, ψ_r) at t = 0 (default: the quadrotor's initial
            position and yaw, so it starts holding where it is).
        max_position_error: the leash on the position error [m].

    Returns:
        The QuadrotorVelocityController (named "quadrotor_velocity_controller"):
        its ``velocity_reference`` input is left for the caller to connect, its
        ``rotor_command`` drives ``quadrotor.rotor_command``.
    """
    params = quadrotor.params if params is None else params
    K, u0 = hover_lqr(params, Q=Q, R=R)
    if reference_initial is None:
        X = quadrotor.X_WB_initial
        yaw = RollPitchYaw(X.rotation()).yaw_angle()
        reference_initial = np.concatenate([X.translation(), [yaw]])
    controller = builder.AddNamedSystem(
        "quadrotor_velocity_controller",
        QuadrotorVelocityController(K, u0, reference_initial=reference_initial,
                                    max_position_error=max_position_error))
    builder.Connect(quadrotor.state, controller.GetInputPort("state"))
    builder.Connect(controller.GetOutputPort("rotor_command"), quadrotor.rotor_command)
    return controller
