"""Every scheme, written once: how it turns a sensor's measurements into the ports
a law reads (or into a camera twist of its own).

A scheme function is ``add_<scheme>(builder, config, goal, measurements, settings)
-> SchemePorts``: ``config`` its config (``scheme_configs``), ``goal`` the
``Goal``, ``measurements`` the sensor's ``Measurements``, ``settings`` the
scenario's ``ServoSettings`` (λ, period and threshold, for schemes whose law is
their own). ``add_scheme`` picks the function of a config; ``add_servo_law`` adds
the standard law v = −λ L̂⁺ e (+ feed-forward) where the scheme has none. The same
function serves every robot: a pose-based scheme on a sensor that measures no
pose estimates it from the image points (PnP, 34.6).
"""

import functools

import numpy as np
from pydrake.systems.primitives import Adder, ConstantVectorSource, Gain

from drake_vs.control.trajectory import plan_feature_trajectory
from drake_vs.features.depth_scaled import depth_scaled_features_from_points
from drake_vs.features.hybrid import (
    hybrid_25d_feature,
    hybrid_25d_feature_from_measurements,
    hybrid_tc_xg_feature,
    homography_reference,
)
from drake_vs.features.lines import polygon_edge_line_features_from_points
from drake_vs.features.moments import moment_features_from_points
from drake_vs.features.points import point_interaction_matrix
from drake_vs.features.polar import polar_features_from_points
from drake_vs.features.spherical import spherical_features_from_points
from drake_vs.features.stereo import stereo_features_from_points
from drake_vs.interaction.analytic import with_interaction_mode
from drake_vs.loops import scheme_configs as configs
from drake_vs.loops.estimated_interaction import add_estimated_interaction, is_estimated
from drake_vs.loops.law_configs import law_gain
from drake_vs.loops.ports import SchemePorts
from drake_vs.systems import (
    FeaturesFromPose,
    FeaturesFromVectors,
    FeatureTrajectorySource,
    HomographyEstimator,
    InteractionMatrixEstimator,
    PartitionedController,
    PoseEstimator,
    PoseFeatures,
    SwitchingController,
    VisualServoController,
)

__all__ = ["add_scheme", "add_servo_law"]


def add_scheme(builder, config, goal, measurements, settings):
    """Adds the scheme of ``config`` (a scheme config) and returns its SchemePorts."""
    try:
        add = _SCHEMES[type(config)]
    except KeyError:
        raise ValueError(f"scheme: {type(config).__name__} is not a scheme config") from None
    return add(builder, config, goal, measurements, settings)


def add_servo_law(builder, scheme, settings):
    """The law of ``scheme`` (SchemePorts): its own controller, or a
    VisualServoController (λ, period and threshold from ``settings``) wired to
    its ports. Returns the system with ``camera_twist``, ``error``, ``status``."""
    if scheme.controller is not None:
        return scheme.controller
    controller = builder.AddNamedSystem("controller", VisualServoController(
        num_features=scheme.features.size(), gain=law_gain(settings.gain),
        period=settings.period,
        num_visibility_flags=scheme.visibility.size(),
        convergence_threshold=settings.stop_error,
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


# ---------------------------------------------------------------- shared wiring


def _constant(builder, name, value):
    return builder.AddNamedSystem(name, ConstantVectorSource(
        np.asarray(value, dtype=float))).get_output_port()


def _error(builder, features, desired):
    """e = s − s* as a port (C++ primitives: free unless evaluated)."""
    k = features.size()
    negate = builder.AddNamedSystem("negated_desired_features", Gain(-1.0, k))
    builder.Connect(desired, negate.get_input_port())
    error = builder.AddNamedSystem("feature_error", Adder(2, k))
    builder.Connect(features, error.get_input_port(0))
    builder.Connect(negate.get_output_port(), error.get_input_port(1))
    return error.get_output_port()


def _target_pose(builder, goal, measurements):
    """(X_CO port, visibility port): the sensor's pose, or PnP's from the image
    points and the target model (its ``valid`` then gates the law)."""
    if measurements.X_CO is not None:
        return measurements.X_CO, measurements.visibility
    estimator = builder.AddNamedSystem("pose_estimator", PoseEstimator(p_OP=goal.p_OP))
    for name in ("features", "visibility"):
        builder.Connect(getattr(measurements, name), estimator.GetInputPort(name))
    return estimator.GetOutputPort("X_CO"), estimator.GetOutputPort("valid")


def _feature_system_ports(builder, system, visibility):
    """SchemePorts of a FeaturesFromPose / FeaturesFromVectors system."""
    features = system.GetOutputPort("features")
    desired = system.GetOutputPort("desired_features")
    return SchemePorts(
        features=features, desired_features=desired,
        error=_error(builder, features, desired), visibility=visibility,
        interaction_matrix=system.GetOutputPort("interaction_matrix"),
        interaction_matrix_pinv=system.GetOutputPort("interaction_matrix_pinv"),
        condition_number=system.GetOutputPort("condition_number"))


def _pose_feature_scheme(builder, name, system, goal, measurements):
    """Wires a system with an X_CO input (PoseFeatures, FeaturesFromPose)."""
    X_CO, visibility = _target_pose(builder, goal, measurements)
    system = builder.AddNamedSystem(name, system)
    builder.Connect(X_CO, system.GetInputPort("X_CO"))
    return _feature_system_ports(builder, system, visibility)


# ---------------------------------------------------------------- the schemes


def add_ibvs_points(builder, config, goal, measurements, settings):
    s_star, Z_star = goal.s_star, goal.Z_star
    features = measurements.features
    error_time_derivative = None
    if config.planned_duration > 0:
        plan = builder.AddNamedSystem("feature_plan", FeatureTrajectorySource(
            trajectory=plan_feature_trajectory(goal.s_initial, s_star,
                                               config.planned_duration)))
        desired = plan.GetOutputPort("desired_features")
        error_time_derivative = plan.GetOutputPort("error_time_derivative")
    else:
        desired = _constant(builder, "desired_features", s_star)
    if is_estimated(config):
        learned = add_estimated_interaction(builder, config, features, goal, settings,
                                            point_interaction_matrix)
        return SchemePorts(
            features=features, desired_features=desired,
            error=_error(builder, features, desired), visibility=measurements.visibility,
            error_time_derivative=error_time_derivative,
            convergence_start_time=config.planned_duration,
            true_interaction_matrix=_current_interaction_matrix(builder, goal,
                                                                measurements),
            **learned)
    estimator = builder.AddNamedSystem("interaction", InteractionMatrixEstimator(
        mode=config.interaction, desired_features=s_star, desired_depths=Z_star))
    builder.Connect(features, estimator.GetInputPort("features"))
    depths = (measurements.depths if config.depth == "measured"
              else _constant(builder, "desired_depths", Z_star))
    builder.Connect(depths, estimator.GetInputPort("depths"))
    true_L = estimator.GetOutputPort("interaction_matrix")
    if (config.interaction, config.depth) != ("current", "measured"):
        true_L = _current_interaction_matrix(builder, goal, measurements)
    return SchemePorts(
        features=features, desired_features=desired,
        error=_error(builder, features, desired), visibility=measurements.visibility,
        interaction_matrix=estimator.GetOutputPort("interaction_matrix"),
        interaction_matrix_pinv=estimator.GetOutputPort("interaction_matrix_pinv"),
        condition_number=estimator.GetOutputPort("condition_number"),
        error_time_derivative=error_time_derivative,
        convergence_start_time=config.planned_duration, true_interaction_matrix=true_L)


def _current_interaction_matrix(builder, goal, measurements):
    """L_e = L(s, Z) of the measured points (34.12), for the stability margins."""
    estimator = builder.AddNamedSystem("true_interaction", InteractionMatrixEstimator(
        mode="current", desired_features=goal.s_star, desired_depths=goal.Z_star))
    builder.Connect(measurements.features, estimator.GetInputPort("features"))
    builder.Connect(measurements.depths, estimator.GetInputPort("depths"))
    return estimator.GetOutputPort("interaction_matrix")


def _add_pbvs(feature, builder, config, goal, measurements, settings):
    return _pose_feature_scheme(builder, "pose_features",
                                PoseFeatures(feature=feature, X_CdO=goal.X_CdO),
                                goal, measurements)


def _point_law_ports(builder, controller, goal, measurements):
    """A scheme whose own law reads the image points, depths and visibility."""
    for name in ("features", "depths", "visibility"):
        builder.Connect(getattr(measurements, name), controller.GetInputPort(name))
    desired = _constant(builder, "desired_features", goal.s_star)
    return SchemePorts(
        features=measurements.features, desired_features=desired,
        error=_error(builder, measurements.features, desired),
        visibility=measurements.visibility, controller=controller)


def add_partitioned(builder, config, goal, measurements, settings):
    controller = builder.AddNamedSystem("controller", PartitionedController(
        desired_features=goal.s_star, gain=law_gain(settings.gain),
        gain_vz=config.gain_vz, gain_wz=config.gain_wz, period=settings.period,
        convergence_threshold=settings.stop_error))
    return _point_law_ports(builder, controller, goal, measurements)


def add_switching(builder, config, goal, measurements, settings):
    controller = builder.AddNamedSystem("controller", SwitchingController(
        desired_features=goal.s_star, desired_depths=goal.Z_star, X_CdO=goal.X_CdO,
        gain=law_gain(settings.gain), gamma_I=config.gamma_I, gamma_P=config.gamma_P,
        period=settings.period, interaction=config.interaction,
        convergence_threshold=settings.stop_error))
    X_CO, _ = _target_pose(builder, goal, measurements)
    builder.Connect(X_CO, controller.GetInputPort("X_CO"))
    ports = _point_law_ports(builder, controller, goal, measurements)
    ports.extra_outputs["active_law"] = controller.GetOutputPort("active_law")
    return ports


def _add_hybrid(feature, builder, config, goal, measurements, settings):
    X_CdO, centre = goal.X_CdO.GetAsMatrix4(), goal.p_OP.mean(axis=0)
    return _pose_feature_scheme(
        builder, "scheme_features", FeaturesFromPose(
            feature_function=lambda X_CO: feature(X_CO, X_CdO, centre), num_features=6),
        goal, measurements)


def add_hybrid_25d_homography(builder, config, goal, measurements, settings):
    """ᶜ*R_c and ρ_Z = Z/Z* of the point seen at the centroid of s* from the
    homography between the current points and s* (34.26–34.29)."""
    reference = homography_reference(goal.s_star, goal.Z_star,
                                     goal.X_CdO.rotation().matrix()[:, 2])
    homography = builder.AddNamedSystem("homography", HomographyEstimator(
        desired_features=goal.s_star, n_star_hint=reference.n_star_hint))
    for name in ("features", "visibility"):
        builder.Connect(getattr(measurements, name), homography.GetInputPort(name))

    def feature(reference_point, depth_ratio, theta_u):
        return hybrid_25d_feature_from_measurements(
            reference_point[0], reference_point[1], depth_ratio[0], theta_u,
            reference.Z_star, x_star=reference.x_star, y_star=reference.y_star)

    inputs = (("reference_point", 2), ("depth_ratio", 1), ("theta_u", 3))
    hybrid = builder.AddNamedSystem("hybrid_features", FeaturesFromVectors(
        input_sizes=inputs, feature_function=feature, num_features=6))
    for name, _ in inputs:
        builder.Connect(homography.GetOutputPort(name), hybrid.GetInputPort(name))
    return _feature_system_ports(builder, hybrid, homography.GetOutputPort("valid"))


# Image features of the measured points (s, Z) toward (s*, Z*), each a function
# of the scheme's config returning (s, Z, s*, Z*) → FeatureSet; "nan" marks a
# point behind the camera lost (the law then stops).
def _polar(config):
    def features(s, Z, s_star, Z_star):
        fs, _theta_defined = polar_features_from_points(s, Z, s_star, Z_star,
                                                        invalid="nan")
        return fs
    return features


def _spherical(config):
    return functools.partial(spherical_features_from_points, invalid="nan")


def _uvz(config):
    return functools.partial(depth_scaled_features_from_points, K=None, invalid="nan")


def _stereo(config):
    X_LR = config.X_LR.GetDeterministicValue().GetAsMatrix4()
    return functools.partial(stereo_features_from_points, X_LR=X_LR, invalid="nan")


def _lines(config):
    return functools.partial(polygon_edge_line_features_from_points, invalid="nan")


def _moments(config):
    def features(s, Z, s_star, Z_star):
        fs, _alpha_defined = moment_features_from_points(s, Z, s_star, Z_star,
                                                         invalid="nan")
        return fs
    return features


def _image_feature_scheme(family, builder, config, goal, measurements, settings):
    s_star, Z_star = goal.s_star, goal.Z_star
    function = family(config)
    num_features = np.size(function(s_star, Z_star, s_star, Z_star).s)

    def add(name, mode):
        system = builder.AddNamedSystem(name, FeaturesFromVectors(
            input_sizes=(("features", s_star.size), ("depths", Z_star.size)),
            feature_function=with_interaction_mode(
                lambda s, Z: function(s, Z, s_star, Z_star), mode, s_star, Z_star),
            num_features=num_features))
        builder.Connect(measurements.features, system.GetInputPort("features"))
        builder.Connect(measurements.depths, system.GetInputPort("depths"))
        return system

    estimated = is_estimated(config)
    system = add("scheme_features", "current" if estimated else config.interaction)
    ports = _feature_system_ports(builder, system, measurements.visibility)
    # L_e of the measured features, for the stability margins (34.13), (34.14).
    current = system if estimated or config.interaction == "current" else add(
        "true_scheme_features", "current")
    ports.true_interaction_matrix = current.GetOutputPort("interaction_matrix")
    if estimated:
        def analytic_L(s, Z):
            return np.asarray(function(s, Z, s_star, Z_star).L)

        learned = add_estimated_interaction(builder, config, ports.features, goal,
                                            settings, analytic_L)
        ports.extra_outputs.update(learned.pop("extra_outputs"))
        for name, port in learned.items():
            setattr(ports, name, port)
    return ports


_SCHEMES = {
    configs.IbvsPoints: add_ibvs_points,
    configs.PbvsCto: functools.partial(_add_pbvs, "cto"),
    configs.PbvsCstarTc: functools.partial(_add_pbvs, "cstar_tc"),
    configs.Partitioned: add_partitioned,
    configs.Switching: add_switching,
    configs.Hybrid25d: functools.partial(_add_hybrid, hybrid_25d_feature),
    configs.Hybrid25dHomography: add_hybrid_25d_homography,
    configs.HybridTcXg: functools.partial(_add_hybrid, hybrid_tc_xg_feature),
    configs.IbvsPolar: functools.partial(_image_feature_scheme, _polar),
    configs.IbvsSpherical: functools.partial(_image_feature_scheme, _spherical),
    configs.IbvsUvz: functools.partial(_image_feature_scheme, _uvz),
    configs.IbvsStereo: functools.partial(_image_feature_scheme, _stereo),
    configs.IbvsLines: functools.partial(_image_feature_scheme, _lines),
    configs.IbvsMoments: functools.partial(_image_feature_scheme, _moments),
}
