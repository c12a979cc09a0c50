"""The image-feature schemes on the measured points (s, Z), each a family of
layer-2 features of (s, Z, s*, Z*), with any L̂ mode: analytic (34.2.2) or
learned from motion (34.2.9)."""

import functools

import numpy as np

from drake_vs.features.centroid import centroid_feature, centroid_interaction_matrix
from drake_vs.features.depth_scaled import depth_scaled_features_from_points
from drake_vs.features.ellipse import ellipse_features_from_points
from drake_vs.features.feature_set import FeatureSet
from drake_vs.features.lines import polygon_edge_line_features_from_points
from drake_vs.features.moments import moment_features_from_points
from drake_vs.features.polar import polar_features_from_points
from drake_vs.features.spherical import spherical_features_from_points
from drake_vs.features.stereo import stereo_features_from_points
from drake_vs.interaction.analytic import with_interaction_mode
from drake_vs.loops import scheme_configs as configs
from drake_vs.loops.estimated_interaction import add_estimated_interaction, is_estimated
from drake_vs.loops.scheme_wiring import feature_system_ports
from drake_vs.systems import FeaturesFromVectors

__all__ = ["IMAGE_FEATURE_SCHEMES", "add_centroid", "centroid_features_from_points"]


# Image features of the measured points (s, Z) toward (s*, Z*), each a function
# of the scheme's config returning (s, Z, s*, Z*) → FeatureSet; "nan" marks a
# point behind the camera lost (the law then stops).
def _feature_set_of(function):
    """A family whose function returns (FeatureSet, whether an angle is defined),
    as a function of the FeatureSet alone."""
    def features(s, Z, s_star, Z_star):
        return function(s, Z, s_star, Z_star, invalid="nan")[0]
    return features


def _polar(config):
    return _feature_set_of(polar_features_from_points)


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
    return _feature_set_of(moment_features_from_points)


def _ellipse(config):
    return functools.partial(ellipse_features_from_points, invalid="nan")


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
    ports = feature_system_ports(builder, system, measurements.visibility)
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


def centroid_features_from_points(s, Z, s_star, Z_star, depth="measured"):
    """The centroid scheme's FeatureSet: s = (x̄, ȳ) of the points s, s* that of
    s*, L the mean of the points' L_x (34.12) at the measured Z (``depth``
    "measured") or at Z*. A point not measured (not finite, Z ≤ 0: a detector's
    lost disk) makes s NaN and L 0: the law then reports FEATURES_LOST and a
    joint-space law with Ĵ_s = L J = 0 commands nothing."""
    s, Z = np.asarray(s, dtype=float), np.asarray(Z, dtype=float)
    centroid_star = centroid_feature(s_star)
    if not (np.all(np.isfinite(s)) and np.all(np.isfinite(Z)) and np.all(Z > 0.0)):
        return FeatureSet(np.full(2, np.nan), centroid_star, np.zeros((2, 6)))
    L = centroid_interaction_matrix(s, Z if depth == "measured" else Z_star)
    return FeatureSet(centroid_feature(s), centroid_star, L)


def add_centroid(builder, config, goal, measurements, settings):
    """Gaze control on the points' centroid (k = 2), L̂ with ``config.depth``."""
    s_star, Z_star = goal.s_star, goal.Z_star

    def add(name, depth):
        system = builder.AddNamedSystem(name, FeaturesFromVectors(
            input_sizes=(("features", s_star.size), ("depths", Z_star.size)),
            feature_function=lambda s, Z: centroid_features_from_points(
                s, Z, s_star, Z_star, depth), num_features=2))
        builder.Connect(measurements.features, system.GetInputPort("features"))
        builder.Connect(measurements.depths, system.GetInputPort("depths"))
        return system

    system = add("scheme_features", config.depth)
    ports = feature_system_ports(builder, system, measurements.visibility)
    current = system if config.depth == "measured" else add("true_scheme_features",
                                                            "measured")
    ports.true_interaction_matrix = current.GetOutputPort("interaction_matrix")
    return ports


# Each image-feature config's scheme function.
IMAGE_FEATURE_SCHEMES = {
    configs.Centroid: add_centroid,
    configs.IbvsPolar: functools.partial(_image_feature_scheme, _polar),
    configs.IbvsSpherical: functools.partial(_image_feature_scheme, _spherical),
    configs.IbvsUvz: functools.partial(_image_feature_scheme, _uvz),
    configs.IbvsStereo: functools.partial(_image_feature_scheme, _stereo),
    configs.IbvsLines: functools.partial(_image_feature_scheme, _lines),
    configs.IbvsMoments: functools.partial(_image_feature_scheme, _moments),
    configs.IbvsEllipse: functools.partial(_image_feature_scheme, _ellipse),
}
