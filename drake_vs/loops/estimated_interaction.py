"""L̂ learned from the motions observed (34.2.9) in place of an analytic one: what
a scheme with ``interaction: batch`` or ``broyden`` adds (its
``NumericalInteraction`` settings), and the robot's side, the probe twist added
to the law's command."""

from pydrake.systems.primitives import Adder

from drake_vs.loops.scheme_configs import NUMERICAL_MODES
from drake_vs.systems import NumericalInteractionEstimator

__all__ = ["add_estimated_interaction", "add_probing_to_command", "is_estimated"]


def is_estimated(config):
    """Whether ``config``'s L̂ is learned from motion."""
    return getattr(config, "interaction", None) in NUMERICAL_MODES


def add_estimated_interaction(builder, config, features, goal, settings, analytic_L):
    """Adds a NumericalInteractionEstimator on ``features`` (the scheme's s port)
    and returns the SchemePorts fields it provides.

    ``analytic_L(s, Z)`` is the scheme's L at image points s and depths Z: a
    Broyden start other than probing is analytic_L at the start or the goal with
    the depths × ``depth_scale`` (a coarse guess, 34.2.9).
    """
    numerical = config.numerical
    initial = None
    if config.interaction == "broyden" and numerical.initial != "probing":
        s, Z = ((goal.s_initial, goal.Z_initial) if numerical.initial == "initial_pose"
                else (goal.s_star, goal.Z_star))
        initial = analytic_L(s, numerical.depth_scale * Z)
    estimator = builder.AddNamedSystem("numerical_interaction", NumericalInteractionEstimator(
        period=settings.period, num_features=features.size(), mode=config.interaction,
        pattern=numerical.pattern, amplitude=numerical.amplitude,
        num_probes=numerical.num_probes, alpha=numerical.alpha,
        min_motion=numerical.min_motion, initial_interaction=initial))
    builder.Connect(features, estimator.GetInputPort("features"))
    return dict(
        interaction_matrix=estimator.GetOutputPort("interaction_matrix"),
        interaction_matrix_pinv=estimator.GetOutputPort("interaction_matrix_pinv"),
        condition_number=estimator.GetOutputPort("condition_number"),
        probe_twist=estimator.GetOutputPort("probe_twist"),
        motion_input=estimator.GetInputPort("applied_twist"),
        extra_outputs={"probing": estimator.GetOutputPort("probing")})


def add_probing_to_command(builder, scheme, law, applied_twist):
    """The twist the robot gets: the law's, plus the probes of a scheme whose L̂
    is learned (the law commands zero while L̂⁺ = 0, during probing). Connects
    the estimator's motion input to the robot's ``applied_twist``. Returns the
    commanded twist port."""
    if scheme.probe_twist is None:
        return law.GetOutputPort("camera_twist")
    if applied_twist is None:
        raise ValueError("scheme.interaction: an L̂ learned from motion needs the "
                         "robot's applied twist, which this robot does not give")
    builder.Connect(applied_twist, scheme.motion_input)
    command = builder.AddNamedSystem("commanded_twist", Adder(2, 6))
    builder.Connect(law.GetOutputPort("camera_twist"), command.get_input_port(0))
    builder.Connect(scheme.probe_twist, command.get_input_port(1))
    return command.get_output_port()
