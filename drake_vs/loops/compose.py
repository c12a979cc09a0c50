"""The one closed-loop composition: sensor measurements → scheme → law → robot,
and the outputs every loop exports for the runner."""

from drake_vs.loops.estimated_interaction import add_probing_to_command
from drake_vs.loops.laws import add_servo_law
from drake_vs.loops.schemes import add_scheme
from drake_vs.loops.tracking import add_tracking
from drake_vs.systems import ServoDiagnostics

__all__ = ["AddServoScheme", "ExportLoopOutputs"]


def AddServoScheme(builder, *, settings, goal, measurements, camera_twist_input=None,
                   applied_twist=None, camera=None, X_WC=None, V_WO=None, X_CO=None):
    """Adds ``settings.scheme`` on ``measurements``, its tracking estimate of
    ∂e/∂t (``settings.tracking``, 34.8) and its law, and connects the
    commanded twist (the law's, plus the probes of an L̂ learned from motion,
    34.2.9) to the robot's ``camera_twist_input`` if given (a robot that reads the
    law otherwise connects it itself). ``applied_twist``, the robot's output of
    the twist it applied, feeds an L̂ learned from motion and the tracking
    estimate (without it, a tracking law measures the camera's motion from
    ``X_WC``); ``camera`` (the PinholeCamera measured with) converts an LQG or
    Kalman law's noise from pixels; ``V_WO`` (the target's body twist) and
    ``X_CO`` (its true pose in the camera frame; default ``measurements.X_CO``)
    feed the KnownTwist law.

    Returns:
        (SchemePorts, with ``commanded_twist`` set; the law's system with
        ``camera_twist``, ``error``, ``status``).
    """
    scheme = add_scheme(builder, settings.scheme, goal, measurements, settings)
    scheme.extra_outputs.update(add_tracking(
        builder, scheme, settings, camera=camera, applied_twist=applied_twist,
        X_WC=X_WC, X_CO=measurements.X_CO if X_CO is None else X_CO, V_WO=V_WO))
    law = add_servo_law(builder, scheme, settings, camera)
    scheme.commanded_twist = add_probing_to_command(builder, scheme, law, applied_twist)
    if camera_twist_input is not None:
        builder.Connect(scheme.commanded_twist, camera_twist_input)
    return scheme, law


def ExportLoopOutputs(builder, *, scheme, law, measurements, X_CO, X_WC, command_scale,
                      extra=None):
    """Exports the outputs the runner and reports read, under the same names for
    every loop: ``camera_twist``, ``status``, ``error`` (the law's, sampled),
    ``features``, ``desired_features``, ``condition_number`` (where the law has
    an L̂), the scheme's extra outputs, ``X_CO`` (the true target pose, for the
    trace), ``X_WC``, ``image_points``, ``depths``, ``visibility`` (the sensor's),
    ``command_scale`` (the robot's: the fraction of the law's command it
    executed, 1 as commanded, below 1 clipped, 0 rejected or blocked), the law's
    ``gain`` and ``gain_solves`` (LQG) where it has them, ServoDiagnostics' ``singular_values``,
    ``perceptibility``, ``stability_margins``, ``margins_valid`` and
    ``interaction_error`` where the scheme has an L̂, and ``extra`` (name → port)."""
    commanded = scheme.commanded_twist
    builder.ExportOutput(law.GetOutputPort("camera_twist") if commanded is None
                         else commanded, "camera_twist")
    for name in ("status", "error"):
        builder.ExportOutput(law.GetOutputPort(name), name)
    builder.ExportOutput(scheme.features, "features")
    builder.ExportOutput(scheme.desired_features, "desired_features")
    if scheme.condition_number is not None:
        builder.ExportOutput(scheme.condition_number, "condition_number")
    ports = dict(scheme.extra_outputs)
    ports.update(X_CO=X_CO, X_WC=X_WC, image_points=measurements.features,
                 depths=measurements.depths, visibility=measurements.visibility,
                 command_scale=command_scale)
    for name in ("gain", "gain_solves"):
        if law.HasOutputPort(name):
            ports[name] = law.GetOutputPort(name)
    if scheme.interaction_matrix is not None and scheme.interaction_matrix_pinv is not None:
        ports.update(_add_diagnostics(builder, scheme))
    ports.update(extra or {})
    for name, port in ports.items():
        builder.ExportOutput(port, name)


def _add_diagnostics(builder, scheme):
    """ServoDiagnostics of the scheme's L̂ (and its L_e, where known); its
    outputs by name."""
    diagnostics = builder.AddNamedSystem("diagnostics", ServoDiagnostics(
        num_features=scheme.features.size()))
    builder.Connect(scheme.interaction_matrix,
                    diagnostics.GetInputPort("interaction_matrix"))
    builder.Connect(scheme.interaction_matrix_pinv,
                    diagnostics.GetInputPort("interaction_matrix_pinv"))
    if scheme.true_interaction_matrix is not None:
        builder.Connect(scheme.true_interaction_matrix,
                        diagnostics.GetInputPort("true_interaction_matrix"))
    return {name: diagnostics.GetOutputPort(name) for name in (
        "singular_values", "perceptibility", "stability_margins", "margins_valid",
        "interaction_error")}
