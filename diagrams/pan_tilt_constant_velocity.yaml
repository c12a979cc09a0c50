# Gaze control of a target moving at constant velocity (Handbook ch. 34,
# Fig. 34.16; 34.8): the plate, 2 m in front of the pan-tilt head and facing it,
# crosses the view from left to right at 0.15 m/s for 8 s while the head keeps
# its disks' centroid at the image centre (joint_law: direct, 34.38). Without
# compensation the centroid lags by a constant error e = b/λ (34.32); change
# `tracking` to !Integral {gain: 0.02}, !FiniteDifference {}, !Kalman {} or
# !KnownTwist {} to see the feed-forward ∂ê/∂t cancel it (steady_pixel_error_rms
# in summary.json, over the last steady_window seconds).
diagram: pan_tilt
scheme: !Centroid {}
gain: 2.0
period: 0.05
q_initial: [0.24, 0.0]
X_WO:
  translation: [2.05, 0.5, 1.2]
  rotation: !Rpy {deg: [90.0, 0.0, -90.0]}
target: !ConstantVelocity {twist: [0.15, 0.0, 0.0, 0.0, 0.0, 0.0]}
tracking: !NoCompensation {}
duration: 8.0
steady_window: 3.0
