"""The free camera's schemes: how each one turns the projected target (points and
pose) into the controller's inputs, or into a camera twist of its own.

Every scheme is a function ``add(builder, scenario, r, projector) -> SchemePorts``
registered in ``SCHEMES``; ``free_camera.build`` wires the rest (camera, projector,
controller, exports) the same way for all of them.
"""

from pydrake.systems.primitives import ConstantVectorSource

import numpy as np

from drake_vs.diagrams._schemes import (
    SchemePorts,
    add_hybrid_25d_from_homography,
    feature_system_ports,
)
from drake_vs.features.feature_set import FeatureSet
from drake_vs.features.depth_scaled import depth_scaled_pixel_points
from drake_vs.features.hybrid import hybrid_25d_feature, hybrid_tc_xg_feature
from drake_vs.features.lines import line_features
from drake_vs.features.moments import moment_features
from drake_vs.features.points import project_points
from drake_vs.features.polar import polar_features
from drake_vs.features.spherical import spherical_features
from drake_vs.features.stereo import stereo_point_features
from drake_vs.interaction.analytic import with_interaction_mode
from drake_vs.control.trajectory import plan_feature_trajectory
from drake_vs.systems import (
    FeaturesFromPose,
    FeatureTrajectorySource,
    InteractionMatrixEstimator,
    PartitionedController,
    PoseFeatures,
    SwitchingController,
)


def add_ibvs_points(builder, scenario, r, projector):
    """IBVS on the image points (34.12) with the L̂ of ``scenario.interaction``;
    with ``planned_duration`` T > 0, toward a planned s*(t) from s(0) to s* in T
    seconds, with the feed-forward L̂⁺ ṡ* (34.5.3)."""
    s_star, Z_star = project_points(r.X_CdO.GetAsMatrix4(), r.p_OP)
    features = projector.GetOutputPort("features")
    error_time_derivative = None
    if scenario.planned_duration > 0:
        s_initial, _ = project_points(r.X_CO_initial.GetAsMatrix4(), r.p_OP)
        plan = builder.AddNamedSystem("feature_plan", FeatureTrajectorySource(
            trajectory=plan_feature_trajectory(s_initial, s_star,
                                               scenario.planned_duration)))
        desired = plan.GetOutputPort("desired_features")
        error_time_derivative = plan.GetOutputPort("error_time_derivative")
    else:
        desired = builder.AddNamedSystem(
            "desired_features", ConstantVectorSource(s_star)).get_output_port()
    estimator = builder.AddNamedSystem("interaction", InteractionMatrixEstimator(
        mode=scenario.interaction, desired_features=s_star, desired_depths=Z_star))
    builder.Connect(features, estimator.GetInputPort("features"))
    builder.Connect(projector.GetOutputPort("depths"), estimator.GetInputPort("depths"))
    return SchemePorts(
        features=features, desired_features=desired,
        interaction_matrix_pinv=estimator.GetOutputPort("interaction_matrix_pinv"),
        condition_number=estimator.GetOutputPort("condition_number"),
        error_time_derivative=error_time_derivative,
        convergence_start_time=max(scenario.planned_duration, 0.0))


def _point_controller_ports(builder, projector, controller, s_star):
    """Wires a PartitionedController / SwitchingController to the projector."""
    for name in ("features", "depths", "visibility"):
        builder.Connect(projector.GetOutputPort(name), controller.GetInputPort(name))
    desired = builder.AddNamedSystem(
        "desired_features", ConstantVectorSource(s_star)).get_output_port()
    # No L̂ to condition: report 1 (the trace's column stays meaningful).
    condition = builder.AddNamedSystem(
        "condition_number", ConstantVectorSource([1.0])).get_output_port()
    return SchemePorts(features=projector.GetOutputPort("features"),
                       desired_features=desired, condition_number=condition,
                       controller=controller)


def add_partitioned(builder, scenario, r, projector):
    """The partitioned law (34.4.2): α → ω_z, polygon area → v_z, points → v_xy."""
    s_star, _ = project_points(r.X_CdO.GetAsMatrix4(), r.p_OP)
    controller = builder.AddNamedSystem("controller", PartitionedController(
        desired_features=s_star, gain=scenario.gain, gain_vz=scenario.gain_vz,
        gain_wz=scenario.gain_wz, period=scenario.period,
        convergence_threshold=scenario.stop_error))
    return _point_controller_ports(builder, projector, controller, s_star)


def add_switching(builder, scenario, r, projector):
    """IBVS on the points ⇄ PBVS (ᶜt_o, θu) by the thresholds γ_P, γ_I (34.5.2)."""
    s_star, Z_star = project_points(r.X_CdO.GetAsMatrix4(), r.p_OP)
    controller = builder.AddNamedSystem("controller", SwitchingController(
        desired_features=s_star, desired_depths=Z_star, X_CdO=r.X_CdO,
        gain=scenario.gain, gamma_I=scenario.gamma_I, gamma_P=scenario.gamma_P,
        period=scenario.period, interaction=scenario.interaction,
        convergence_threshold=scenario.stop_error))
    builder.Connect(projector.GetOutputPort("X_CO"), controller.GetInputPort("X_CO"))
    ports = _point_controller_ports(builder, projector, controller, s_star)
    ports.extra_outputs["active_law"] = controller.GetOutputPort("active_law")
    return ports


def add_features_from_pose(builder, projector, system, name):
    """Wires a FeaturesFromPose-like ``system`` on the projector's X_CO."""
    system = builder.AddNamedSystem(name, system)
    builder.Connect(projector.GetOutputPort("X_CO"), system.GetInputPort("X_CO"))
    return feature_system_ports(system)


def _pbvs(feature):
    def add(builder, scenario, r, projector):
        return add_features_from_pose(
            builder, projector, PoseFeatures(feature=feature, X_CdO=r.X_CdO),
            "pose_features")
    add.__doc__ = f"PBVS with the pose features {feature!r} (34.3)."
    return add


def pose_feature_scheme(make_function, num_features, doc):
    """A scheme whose features are a layer-2 function of X_CO:
    ``make_function(scenario, r)`` returns X_CO (4×4) → FeatureSet."""
    def add(builder, scenario, r, projector):
        return add_features_from_pose(
            builder, projector,
            FeaturesFromPose(feature_function=make_function(scenario, r),
                             num_features=num_features(r) if callable(num_features)
                             else num_features),
            "scheme_features")
    add.__doc__ = doc
    return add


def add_hybrid_25d_homography(builder, scenario, r, projector):
    """2.5-D servoing with ᶜ*R_c and ρ_Z from the homography of the image points
    (34.4.1, 34.6) instead of ground truth."""
    s_star, Z_star = project_points(r.X_CdO.GetAsMatrix4(), r.p_OP)
    centre = r.X_CdO.multiply(r.p_OP.mean(axis=0))  # Where the centroid of s* looks.
    return add_hybrid_25d_from_homography(
        builder, features=projector.GetOutputPort("features"),
        visibility=projector.GetOutputPort("visibility"), s_star=s_star,
        Z_star=centre[2], n_star=r.X_CdO.rotation().matrix()[:, 2])


def _first(result):
    """Feature functions that also return flags give (FeatureSet, flags)."""
    return result if isinstance(result, FeatureSet) else result[0]


def _image_scheme(features, size, doc):
    """An image-feature scheme on the target points, any L̂ mode."""
    def make(scenario, r):
        X_CdO = r.X_CdO.GetAsMatrix4()

        def function(X_CO):
            return _first(features(scenario, r, X_CO, X_CdO))
        return with_interaction_mode(function, scenario.interaction, X_CdO)
    return pose_feature_scheme(make, lambda r: size * len(r.p_OP), doc)


def _hybrid_scheme(feature, doc):
    def make(scenario, r):
        X_CdO, centre = r.X_CdO.GetAsMatrix4(), r.p_OP.mean(axis=0)
        return lambda X_CO: feature(X_CO, X_CdO, centre)
    return pose_feature_scheme(make, 6, doc)


def _edges(p_OP):
    """The target polygon's edges as lines: a point and a direction each."""
    return p_OP, np.roll(p_OP, -1, axis=0) - p_OP


SCHEMES = {
    "ibvs_points": add_ibvs_points,
    "pbvs_cto": _pbvs("cto"),
    "pbvs_cstar_tc": _pbvs("cstar_tc"),
    "partitioned": add_partitioned,
    "switching": add_switching,
    "hybrid_25d": _hybrid_scheme(
        hybrid_25d_feature, "2.5-D (34.4.1): (x, y, log Z/Z*, θu) of the target's centre."),
    "hybrid_25d_homography": add_hybrid_25d_homography,
    "hybrid_tc_xg": _hybrid_scheme(
        hybrid_tc_xg_feature, "The hybrid of [40]: (ᶜ*t_c, x_g, θu_z), x_g the centre."),
    "ibvs_polar": _image_scheme(
        lambda sc, r, X, Xd: polar_features(X, r.p_OP, Xd, invalid="nan"), 2,
        "Cylindrical (ρ, θ) image points (34.16)."),
    "ibvs_spherical": _image_scheme(
        lambda sc, r, X, Xd: spherical_features(X, r.p_OP, Xd, invalid="nan"), 3,
        "Points on the unit sphere of the unified camera model (34.2.8)."),
    # In normalised coordinates, (xZ, yZ, Z) = the point in C: in pixels (K ≠ I)
    # the pseudo-inverse weighs the error by KᵀK, and that cost has attractive
    # local minima for a planar target (13 stalls in 40 random starts, measured).
    "ibvs_uvz": _image_scheme(
        lambda sc, r, X, Xd: depth_scaled_pixel_points(X, r.p_OP, Xd, K=None,
                                                       invalid="nan"), 3,
        "(uZ, vZ, Z) of each point [41], in normalised coordinates (K⁻¹ applied)."),
    "ibvs_stereo": _image_scheme(
        lambda sc, r, X, Xd: stereo_point_features(X, r.p_OP, r.X_LR, Xd,
                                                   invalid="nan"), 4,
        "Stereo IBVS (34.2.5): the points in both cameras of the rig (X_LR)."),
    "ibvs_lines": _image_scheme(
        lambda sc, r, X, Xd: line_features(X, *_edges(r.p_OP), Xd, invalid="nan"), 2,
        "Image lines (ρ, θ) of the target polygon's edges (34.2.7)."),
    "ibvs_moments": pose_feature_scheme(
        lambda sc, r: with_interaction_mode(
            lambda X: _first(moment_features(X, r.p_OP, r.X_CdO.GetAsMatrix4(),
                                             invalid="nan")),
            sc.interaction, r.X_CdO.GetAsMatrix4()),
        4, "Moments (x_g, y_g, a, α) of the target polygon (34.2.7): 4 of 6 dof."),
}
