"""The law a scheme's ports drive: the scheme's own, the LQG law (34.5.1) or the
standard v = −λ L̂⁺ e (+ feed-forward), with the scenario's gain."""

from drake_vs.control.lqg import input_weight_for_gain
from drake_vs.loops.law_configs import Lqg, largest_gain, law_gain
from drake_vs.systems import LqgServoController, VisualServoController

__all__ = ["add_servo_law"]


def add_servo_law(builder, scheme, settings, camera=None):
    """The law of ``scheme`` (SchemePorts): its own controller, an
    LqgServoController for ``settings.law`` = ``!Lqg`` (``camera``, a
    PinholeCamera, converts its noise from pixels), or a VisualServoController
    (λ, period and threshold from ``settings``) wired to its ports. Returns the
    system with ``camera_twist``, ``error``, ``status``."""
    if isinstance(settings.law, Lqg):
        return _add_lqg_law(builder, scheme, settings, camera)
    if scheme.controller is not None:
        return scheme.controller
    controller = builder.AddNamedSystem("controller", VisualServoController(
        num_features=scheme.features.size(), gain=law_gain(settings.gain),
        period=settings.period,
        num_visibility_flags=scheme.visibility.size(),
        convergence_threshold=settings.convergence_threshold,
        convergence_start_time=scheme.convergence_start_time))
    for name, port in (("features", scheme.features),
                       ("desired_features", scheme.desired_features),
                       ("interaction_matrix_pinv", scheme.interaction_matrix_pinv),
                       ("condition_number", scheme.condition_number),
                       ("visibility", scheme.visibility),
                       ("error_time_derivative", scheme.error_time_derivative)):
        if port is not None:
            builder.Connect(port, controller.GetInputPort(name))
    return controller


def _add_lqg_law(builder, scheme, settings, camera):
    """An LqgServoController on the scheme's s, s* and L̂ (34.5.1)."""
    law, k = settings.law, scheme.features.size()
    if scheme.interaction_matrix is None:
        raise ValueError(f"law: !Lqg needs the scheme's L̂, and {settings.scheme.name} "
                         f"has a law of its own")
    if k < 6:
        raise ValueError(f"law: !Lqg needs at least 6 features, {settings.scheme.name} "
                         f"has {k}")
    if camera is None:
        raise ValueError("law: !Lqg needs the camera, for its noise in pixels")
    R = law.input_weight or input_weight_for_gain(largest_gain(settings.gain),
                                                  settings.period, law.state_weight)
    # The noise of a normalised image coordinate: σ_px / f (the same σ for every
    # feature of a scheme whose features are not image points).
    sigma_n = law.measurement_noise_px / camera.focal_x
    controller = builder.AddNamedSystem("controller", LqgServoController(
        num_features=k, period=settings.period, Q=law.state_weight, R=R,
        process_noise_std=law.process_noise_ratio * sigma_n,
        measurement_noise_std=sigma_n, resolve_threshold=law.resolve_threshold,
        convergence_threshold=settings.convergence_threshold,
        num_visibility_flags=scheme.visibility.size()))
    for name, port in (("features", scheme.features),
                       ("desired_features", scheme.desired_features),
                       ("interaction_matrix", scheme.interaction_matrix),
                       ("condition_number", scheme.condition_number),
                       ("visibility", scheme.visibility)):
        builder.Connect(port, controller.GetInputPort(name))
    return controller
