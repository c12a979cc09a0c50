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
from drake_vs.features.depth_scaled import (
    depth_scaled_from_image,
    depth_scaled_interaction_matrix,
    depth_scaled_pixel_points,
    intrinsic_matrix,
)
from drake_vs.features.lines import (
    line_features,
    line_from_planes,
    line_interaction_matrix,
    line_plane,
    lines_in_camera,
    project_lines,
    segment_features,
    segment_from_endpoints,
    segment_interaction_matrix,
)
from drake_vs.features.moments import (
    moment_features,
    polygon_moment_features,
    polygon_moments,
    wrap_orientation,
)
from drake_vs.features.polar import (
    cartesian_to_polar,
    polar_error,
    polar_features,
    polar_interaction_matrix,
    polar_to_cartesian,
)
from drake_vs.features.spherical import (
    project_to_sphere,
    project_unified,
    sphere_from_perspective,
    sphere_interaction_matrix,
    spherical_features,
    unified_features,
    unified_interaction_matrix,
    unified_lift,
)
from drake_vs.features.stereo import (
    project_stereo,
    stereo_interaction_matrix,
    stereo_point_features,
    stereo_twist_transform,
)
from drake_vs.features.hybrid import (
    hybrid_25d_feature,
    hybrid_25d_feature_from_measurements,
    hybrid_25d_velocity,
    hybrid_tc_xg_feature,
    hybrid_tc_xg_feature_from_measurements,
    hybrid_tc_xg_velocity,
)
