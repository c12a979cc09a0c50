"""The one closed-loop composition: sensor measurements → scheme → law → robot,
and the outputs every loop exports for the runner."""

from drake_vs.loops.schemes import add_scheme, add_servo_law

__all__ = ["AddServoScheme", "ExportLoopOutputs"]


def AddServoScheme(builder, *, settings, goal, measurements, camera_twist_input=None):
    """Adds ``settings.scheme`` on ``measurements`` and its law, and connects the
    law's ``camera_twist`` to the robot's ``camera_twist_input`` if given (a robot
    that reads the law otherwise connects it itself).

    Returns:
        (SchemePorts, the law's system with ``camera_twist``, ``error``, ``status``).
    """
    scheme = add_scheme(builder, settings.scheme, goal, measurements, settings)
    law = add_servo_law(builder, scheme, settings)
    if camera_twist_input is not None:
        builder.Connect(law.GetOutputPort("camera_twist"), camera_twist_input)
    return scheme, law


def ExportLoopOutputs(builder, *, scheme, law, measurements, X_CO, X_WC, command_scale,
                      extra=None):
    """Exports the outputs the runner and reports read, under the same names for
    every loop: ``camera_twist``, ``status``, ``error`` (the law's, sampled),
    ``features``, ``desired_features``, ``condition_number`` (where the law has
    an L̂), the scheme's extra outputs, ``X_CO`` (the true target pose, for the
    trace), ``X_WC``, ``image_points``, ``depths``, ``visibility`` (the sensor's),
    ``command_scale`` (the robot's: the fraction of the law's command it
    executed, 1 as commanded, below 1 clipped, 0 rejected or blocked) and
    ``extra`` (name → port)."""
    for name in ("camera_twist", "status", "error"):
        builder.ExportOutput(law.GetOutputPort(name), name)
    builder.ExportOutput(scheme.features, "features")
    builder.ExportOutput(scheme.desired_features, "desired_features")
    if scheme.condition_number is not None:
        builder.ExportOutput(scheme.condition_number, "condition_number")
    ports = dict(scheme.extra_outputs)
    ports.update(X_CO=X_CO, X_WC=X_WC, image_points=measurements.features,
                 depths=measurements.depths, visibility=measurements.visibility,
                 command_scale=command_scale)
    ports.update(extra or {})
    for name, port in ports.items():
        builder.ExportOutput(port, name)
