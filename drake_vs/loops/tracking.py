"""The tracking law's wiring (34.8): a TargetMotionEstimator of the scenario's
``tracking`` config on the scheme's e and L̂, feeding the law's
``error_time_derivative`` (beside a planned s*(t)'s −ṡ*, summed)."""

from pydrake.systems.primitives import Adder

from drake_vs.control.tracking import ConstantVelocityKalman
from drake_vs.systems import RealizedTwist, TargetMotionEstimator

__all__ = ["add_tracking"]


def add_tracking(builder, scheme, settings, *, camera=None, applied_twist=None,
                 X_WC=None, X_CO=None, V_WO=None):
    """Adds the estimator of ``settings.tracking`` (nothing for NoCompensation)
    and sets ``scheme.error_time_derivative`` to its estimate (plus the planned
    s*'s, if any). Returns its ``{"error_rate_norm": port}`` for the trace, or {}.

    Args:
        scheme: the SchemePorts (with L̂: ServoSettings checked that).
        settings: the ServoSettings.
        camera: the PinholeCamera measured with (a Kalman law's noise in pixels).
        applied_twist: the robot's twist realised over the last period (at a
            sample); without it a RealizedTwist of ``X_WC`` measures it.
        X_CO, V_WO: the target's true pose in the camera frame and body twist
            (the KnownTwist law).
    """
    config = settings.tracking
    if config.mode is None:
        return {}
    if scheme.interaction_matrix is None:
        raise ValueError(f"tracking: {config.name} needs the scheme's L̂")
    kalman = None
    if config.mode == "kalman":
        if camera is None:
            raise ValueError("tracking: !Kalman needs the camera, for its noise in pixels")
        kalman = ConstantVelocityKalman(
            period=settings.period,
            measurement_noise=config.measurement_noise_px / camera.focal_x,
            acceleration_noise=config.acceleration_noise)
    k = scheme.features.size()
    estimator = builder.AddNamedSystem("target_motion", TargetMotionEstimator(
        mode=config.mode, num_features=k, period=settings.period,
        num_visibility_flags=scheme.visibility.size(),
        integral_gain=getattr(config, "gain", 0.0), kalman=kalman))
    builder.Connect(scheme.error, estimator.GetInputPort("error"))
    builder.Connect(scheme.interaction_matrix, estimator.GetInputPort("interaction_matrix"))
    builder.Connect(scheme.visibility, estimator.GetInputPort("visibility"))
    if applied_twist is None:
        if X_WC is None:
            raise ValueError("tracking: needs the robot's applied twist or its X_WC")
        realized = builder.AddNamedSystem("tracking_realized_twist",
                                          RealizedTwist(period=settings.period))
        builder.Connect(X_WC, realized.GetInputPort("X_WC"))
        applied_twist = realized.GetOutputPort("applied_twist")
    builder.Connect(applied_twist, estimator.GetInputPort("applied_twist"))
    if config.mode == "known":
        if X_CO is None or V_WO is None:
            raise ValueError("tracking: !KnownTwist needs the target's true pose and "
                             "twist")
        builder.Connect(X_CO, estimator.GetInputPort("X_CO"))
        builder.Connect(V_WO, estimator.GetInputPort("V_WO"))
    rate = estimator.GetOutputPort("error_time_derivative")
    if scheme.error_time_derivative is not None:
        adder = builder.AddNamedSystem("error_time_derivative_sum", Adder(2, k))
        builder.Connect(scheme.error_time_derivative, adder.get_input_port(0))
        builder.Connect(rate, adder.get_input_port(1))
        rate = adder.get_output_port()
    scheme.error_time_derivative = rate
    return {"error_rate_norm": estimator.GetOutputPort("error_rate_norm")}
