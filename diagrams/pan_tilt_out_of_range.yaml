# A target the pan-tilt head cannot follow (Handbook ch. 34, Fig. 34.16): the
# plate, 2 m in front of the head, rises at 0.3 m/s for 8 s, above the tilt
# joint's +30° limit. The head tracks it (joint_law: direct, !KnownTwist) until
# the tilt reaches its limit; the JointSpaceMapper then holds it there
# (limited_joint = 2), the centroid drifts up the image while ‖e‖ grows, and the
# run ends `joint_limit` (or `features_lost`, should the disks leave the image
# first), with finite twists and q inside its range throughout.
diagram: pan_tilt
scheme: !Centroid {}
gain: 2.0
period: 0.05
q_initial: [0.0, 0.0]
X_WO:
  translation: [2.05, 0.0, 1.2]
  rotation: !Rpy {deg: [90.0, 0.0, -90.0]}
target: !ConstantVelocity {twist: [0.0, 0.3, 0.0, 0.0, 0.0, 0.0]}
tracking: !KnownTwist {}
duration: 8.0
