"""Visual features and their interaction matrices (layer 2)."""

from drake_vs.features.feature_set import FeatureSet
from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.features.pose import (
    POSE_FEATURES,
    desired_camera_pose,
    pose_feature,
    pose_feature_cstar_tc,
    pose_feature_cto,
)
