"""The free camera's schemes: how each one turns the projected target (points and
pose) into the controller's inputs, or into a camera twist of its own.

Every scheme is a function ``add(builder, scenario, r, projector) -> SchemePorts``
registered in ``SCHEMES``; ``free_camera.build`` wires the rest (camera, projector,
controller, exports) the same way for all of them.
"""

from pydrake.systems.primitives import ConstantVectorSource

from drake_vs.diagrams._schemes import SchemePorts
from drake_vs.features.points import project_points
from drake_vs.systems import (
    FeaturesFromPose,
    InteractionMatrixEstimator,
    PoseFeatures,
)


def add_ibvs_points(builder, scenario, r, projector):
    """IBVS on the image points (34.12) with the L̂ of ``scenario.interaction``."""
    s_star, Z_star = project_points(r.X_CdO.GetAsMatrix4(), r.p_OP)
    features = projector.GetOutputPort("features")
    desired = builder.AddNamedSystem(
        "desired_features", ConstantVectorSource(s_star)).get_output_port()
    estimator = builder.AddNamedSystem("interaction", InteractionMatrixEstimator(
        mode=scenario.interaction, desired_features=s_star, desired_depths=Z_star))
    builder.Connect(features, estimator.GetInputPort("features"))
    builder.Connect(projector.GetOutputPort("depths"), estimator.GetInputPort("depths"))
    return SchemePorts(
        features=features, desired_features=desired,
        interaction_matrix_pinv=estimator.GetOutputPort("interaction_matrix_pinv"),
        condition_number=estimator.GetOutputPort("condition_number"))


def add_features_from_pose(builder, projector, system, name):
    """Wires a FeaturesFromPose-like ``system`` on the projector's X_CO."""
    system = builder.AddNamedSystem(name, system)
    builder.Connect(projector.GetOutputPort("X_CO"), system.GetInputPort("X_CO"))
    return SchemePorts(
        features=system.GetOutputPort("features"),
        desired_features=system.GetOutputPort("desired_features"),
        interaction_matrix_pinv=system.GetOutputPort("interaction_matrix_pinv"),
        condition_number=system.GetOutputPort("condition_number"))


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


SCHEMES = {
    "ibvs_points": add_ibvs_points,
    "pbvs_cto": _pbvs("cto"),
    "pbvs_cstar_tc": _pbvs("cstar_tc"),
}
