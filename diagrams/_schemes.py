"""What every closed loop shares about schemes: the ports a scheme adds, and the
standard controller wired to them."""

import dataclasses

from drake_vs.systems import VisualServoController


@dataclasses.dataclass
class SchemePorts:
    """Output ports a scheme adds to the builder.

    ``features``, ``desired_features``, ``interaction_matrix_pinv`` and
    ``condition_number`` feed the standard VisualServoController; a scheme with a
    law of its own (``controller`` set: a system with ``camera_twist``, ``error``
    and ``status`` outputs, already connected) leaves ``interaction_matrix_pinv``
    None. ``visibility`` (flags, any 0 = lost) replaces the loop's own (the
    detector's or projector's) when set, e.g. by an estimator's ``valid``.
    ``error_time_derivative`` is the optional feed-forward ∂ê/∂t, and
    ``extra_outputs`` maps further names to ports the diagram exports (e.g. the
    active law of the switching scheme). ``convergence_start_time``: no CONVERGED
    before it (planned trajectories).
    """

    features: object
    desired_features: object
    condition_number: object
    interaction_matrix_pinv: object = None
    visibility: object = None
    error_time_derivative: object = None
    controller: object = None
    extra_outputs: dict = dataclasses.field(default_factory=dict)
    convergence_start_time: float = 0.0


def add_controller(builder, scenario, scheme, visibility):
    """Returns ``scheme.controller``, or a VisualServoController (gain, period and
    stop_error from ``scenario``) added and wired to the scheme's ports, with
    ``scheme.visibility`` or else ``visibility`` on its visibility input."""
    if scheme.controller is not None:
        return scheme.controller
    visibility = scheme.visibility or visibility
    controller = builder.AddNamedSystem("controller", VisualServoController(
        num_features=scheme.features.size(), gain=scenario.gain, period=scenario.period,
        num_visibility_flags=visibility.size(),
        convergence_threshold=scenario.stop_error,
        convergence_start_time=scheme.convergence_start_time))
    builder.Connect(scheme.features, controller.GetInputPort("features"))
    builder.Connect(scheme.desired_features, controller.GetInputPort("desired_features"))
    builder.Connect(scheme.interaction_matrix_pinv,
                    controller.GetInputPort("interaction_matrix_pinv"))
    builder.Connect(scheme.condition_number, controller.GetInputPort("condition_number"))
    builder.Connect(visibility, controller.GetInputPort("visibility"))
    if scheme.error_time_derivative is not None:
        builder.Connect(scheme.error_time_derivative,
                        controller.GetInputPort("error_time_derivative"))
    return controller
