"""Every scheme, written once: how it turns a sensor's measurements into the ports
a law reads (or into a camera twist of its own).

A scheme function is ``add_<scheme>(builder, config, goal, measurements, settings)
-> SchemePorts``: ``config`` its config (``scheme_configs``), ``goal`` the
``Goal``, ``measurements`` the sensor's ``Measurements``, ``settings`` the
scenario's ``ServoSettings`` (λ, period and threshold, for schemes whose law is
their own). ``add_scheme`` picks the function of a config (the image-feature
schemes are in ``image_feature_schemes``, the shared wiring in
``scheme_wiring``); ``laws.add_servo_law`` adds the law where the scheme has none
of its own. The same function serves every robot: a pose-based scheme on a sensor that measures no
pose estimates it from the image points (PnP, 34.6).
"""

import functools

from drake_vs.control.trajectory import plan_feature_trajectory
from drake_vs.features.hybrid import (
    hybrid_25d_feature,
    hybrid_25d_feature_from_measurements,
    hybrid_tc_xg_feature,
    homography_reference,
)
from drake_vs.features.points import point_interaction_matrix
from drake_vs.loops import scheme_configs as configs
from drake_vs.loops.estimated_interaction import add_estimated_interaction, is_estimated
from drake_vs.loops.image_feature_schemes import IMAGE_FEATURE_SCHEMES
from drake_vs.loops.law_configs import law_gain
from drake_vs.loops.ports import SchemePorts
from drake_vs.loops.scheme_wiring import (
    constant_port,
    error_port,
    feature_system_ports,
    pose_feature_scheme,
    target_pose,
)
from drake_vs.systems import (
    FeaturesFromPose,
    FeaturesFromVectors,
    FeatureTrajectorySource,
    HomographyEstimator,
    InteractionMatrixEstimator,
    PartitionedController,
    PoseFeatures,
    SwitchingController,
)

__all__ = ["add_scheme"]


def add_scheme(builder, config, goal, measurements, settings):
    """Adds the scheme of ``config`` (a scheme config) and returns its SchemePorts."""
    try:
        add = _SCHEMES[type(config)]
    except KeyError:
        raise ValueError(f"scheme: {type(config).__name__} is not a scheme config") from None
    return add(builder, config, goal, measurements, settings)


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
        desired = constant_port(builder, "desired_features", s_star)
    if is_estimated(config):
        learned = add_estimated_interaction(builder, config, features, goal, settings,
                                            point_interaction_matrix)
        return SchemePorts(
            features=features, desired_features=desired,
            error=error_port(builder, features, desired), visibility=measurements.visibility,
            error_time_derivative=error_time_derivative,
            convergence_start_time=config.planned_duration,
            true_interaction_matrix=_current_interaction_matrix(builder, goal,
                                                                measurements),
            **learned)
    estimator = builder.AddNamedSystem("interaction", InteractionMatrixEstimator(
        mode=config.interaction, desired_features=s_star, desired_depths=Z_star))
    builder.Connect(features, estimator.GetInputPort("features"))
    depths = (measurements.depths if config.depth == "measured"
              else constant_port(builder, "desired_depths", Z_star))
    builder.Connect(depths, estimator.GetInputPort("depths"))
    true_L = estimator.GetOutputPort("interaction_matrix")
    if (config.interaction, config.depth) != ("current", "measured"):
        true_L = _current_interaction_matrix(builder, goal, measurements)
    return SchemePorts(
        features=features, desired_features=desired,
        error=error_port(builder, features, desired), visibility=measurements.visibility,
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
    return pose_feature_scheme(builder, "pose_features",
                                PoseFeatures(feature=feature, X_CdO=goal.X_CdO),
                                goal, measurements)


def _point_law_ports(builder, controller, goal, measurements):
    """A scheme whose own law reads the image points, depths and visibility."""
    for name in ("features", "depths", "visibility"):
        builder.Connect(getattr(measurements, name), controller.GetInputPort(name))
    desired = constant_port(builder, "desired_features", goal.s_star)
    return SchemePorts(
        features=measurements.features, desired_features=desired,
        error=error_port(builder, measurements.features, desired),
        visibility=measurements.visibility, controller=controller)


def add_partitioned(builder, config, goal, measurements, settings):
    controller = builder.AddNamedSystem("controller", PartitionedController(
        desired_features=goal.s_star, gain=law_gain(settings.gain),
        gain_vz=config.gain_vz, gain_wz=config.gain_wz, period=settings.period,
        convergence_threshold=settings.convergence_threshold))
    return _point_law_ports(builder, controller, goal, measurements)


def add_switching(builder, config, goal, measurements, settings):
    controller = builder.AddNamedSystem("controller", SwitchingController(
        desired_features=goal.s_star, desired_depths=goal.Z_star, X_CdO=goal.X_CdO,
        gain=law_gain(settings.gain), gamma_I=config.gamma_I, gamma_P=config.gamma_P,
        period=settings.period, interaction=config.interaction,
        convergence_threshold=settings.convergence_threshold))
    X_CO, _ = target_pose(builder, goal, measurements)
    builder.Connect(X_CO, controller.GetInputPort("X_CO"))
    ports = _point_law_ports(builder, controller, goal, measurements)
    ports.extra_outputs["active_law"] = controller.GetOutputPort("active_law")
    return ports


def _add_hybrid(feature, builder, config, goal, measurements, settings):
    X_CdO, centre = goal.X_CdO.GetAsMatrix4(), goal.p_OP.mean(axis=0)
    return pose_feature_scheme(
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
    return feature_system_ports(builder, hybrid, homography.GetOutputPort("valid"))


_SCHEMES = {
    configs.IbvsPoints: add_ibvs_points,
    configs.PbvsCto: functools.partial(_add_pbvs, "cto"),
    configs.PbvsCstarTc: functools.partial(_add_pbvs, "cstar_tc"),
    configs.Partitioned: add_partitioned,
    configs.Switching: add_switching,
    configs.Hybrid25d: functools.partial(_add_hybrid, hybrid_25d_feature),
    configs.Hybrid25dHomography: add_hybrid_25d_homography,
    configs.HybridTcXg: functools.partial(_add_hybrid, hybrid_tc_xg_feature),
    **IMAGE_FEATURE_SCHEMES,
}
