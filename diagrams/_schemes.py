"""What every closed loop shares about schemes: the ports a scheme adds, and the
standard controller wired to them."""

import dataclasses

import numpy as np

from drake_vs.features.hybrid import hybrid_25d_feature_from_measurements
from drake_vs.systems import FeaturesFromVectors, HomographyEstimator, VisualServoController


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


def feature_system_ports(system, visibility=None):
    """SchemePorts of a system with the FeaturesFromPose outputs (features,
    desired_features, interaction_matrix_pinv, condition_number)."""
    return SchemePorts(
        features=system.GetOutputPort("features"),
        desired_features=system.GetOutputPort("desired_features"),
        interaction_matrix_pinv=system.GetOutputPort("interaction_matrix_pinv"),
        condition_number=system.GetOutputPort("condition_number"),
        visibility=visibility)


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


def add_hybrid_25d_from_homography(builder, *, features, visibility, s_star, Z_star,
                                   n_star):
    """2.5-D servoing (34.4.1) with ᶜ*R_c and ρ_Z = Z/Z* from the homography
    between the current points ``features`` and s* (34.26–34.29), for the reference
    point seen at the centroid of s*. Needs no 3-D model but ``n_star`` (the plane
    normal at the goal, either sign, to pick the decomposition's solution) and ``Z_star`` (the
    reference point's desired depth; only L̂'s gains depend on it).

    Returns:
        SchemePorts, visibility = the homography's ``valid``.
    """
    s_star = np.asarray(s_star, dtype=float).reshape(-1, 2)
    x_star, y_star = s_star.mean(axis=0)
    # The decomposition's normal points away from the camera: orient the hint so.
    n_star = np.asarray(n_star, dtype=float)
    if n_star @ [x_star, y_star, 1.0] < 0:
        n_star = -n_star
    homography = builder.AddNamedSystem("homography", HomographyEstimator(
        desired_features=s_star.ravel(), n_star_hint=n_star))
    builder.Connect(features, homography.GetInputPort("features"))
    builder.Connect(visibility, homography.GetInputPort("visibility"))

    def feature(reference_point, depth_ratio, theta_u):
        return hybrid_25d_feature_from_measurements(
            reference_point[0], reference_point[1], depth_ratio[0], theta_u,
            float(Z_star), x_star=x_star, y_star=y_star)

    inputs = ("reference_point", "depth_ratio", "theta_u")
    hybrid = builder.AddNamedSystem("hybrid_features", FeaturesFromVectors(
        input_sizes=list(zip(inputs, (2, 1, 3))), feature_function=feature,
        num_features=6))
    for name in inputs:
        builder.Connect(homography.GetOutputPort(name), hybrid.GetInputPort(name))
    return feature_system_ports(hybrid, homography.GetOutputPort("valid"))
