"""The wiring every scheme shares: constant ports, e = s − s*, the target pose
(the sensor's or PnP's), and the SchemePorts of a feature system."""

import numpy as np
from pydrake.systems.primitives import Adder, ConstantVectorSource, Gain

from drake_vs.loops.ports import SchemePorts
from drake_vs.systems import PoseEstimator

__all__ = ["constant_port", "error_port", "feature_system_ports", "pose_feature_scheme",
           "target_pose"]


def constant_port(builder, name, value):
    return builder.AddNamedSystem(name, ConstantVectorSource(
        np.asarray(value, dtype=float))).get_output_port()


def error_port(builder, features, desired):
    """e = s − s* as a port (C++ primitives: free unless evaluated)."""
    k = features.size()
    negate = builder.AddNamedSystem("negated_desired_features", Gain(-1.0, k))
    builder.Connect(desired, negate.get_input_port())
    error = builder.AddNamedSystem("feature_error", Adder(2, k))
    builder.Connect(features, error.get_input_port(0))
    builder.Connect(negate.get_output_port(), error.get_input_port(1))
    return error.get_output_port()


def target_pose(builder, goal, measurements):
    """(X_CO port, visibility port): the sensor's pose, or PnP's from the image
    points and the target model (its ``valid`` then gates the law)."""
    if measurements.X_CO is not None:
        return measurements.X_CO, measurements.visibility
    estimator = builder.AddNamedSystem("pose_estimator", PoseEstimator(p_OP=goal.p_OP))
    for name in ("features", "visibility"):
        builder.Connect(getattr(measurements, name), estimator.GetInputPort(name))
    return estimator.GetOutputPort("X_CO"), estimator.GetOutputPort("valid")


def feature_system_ports(builder, system, visibility):
    """SchemePorts of a FeaturesFromPose / FeaturesFromVectors system."""
    features = system.GetOutputPort("features")
    desired = system.GetOutputPort("desired_features")
    return SchemePorts(
        features=features, desired_features=desired,
        error=error_port(builder, features, desired), visibility=visibility,
        interaction_matrix=system.GetOutputPort("interaction_matrix"),
        interaction_matrix_pinv=system.GetOutputPort("interaction_matrix_pinv"),
        condition_number=system.GetOutputPort("condition_number"))


def pose_feature_scheme(builder, name, system, goal, measurements):
    """Wires a system with an X_CO input (PoseFeatures, FeaturesFromPose)."""
    X_CO, visibility = target_pose(builder, goal, measurements)
    system = builder.AddNamedSystem(name, system)
    builder.Connect(X_CO, system.GetInputPort("X_CO"))
    return feature_system_ports(builder, system, visibility)
