# Eye-to-hand visual servoing (diagrams/arm_eye_to_hand.py, 34.9, Fig. 34.15b):
# a fixed 640×480 camera in front of the Viper 850, low and looking up, watches
# four coloured disks on a plate on the flange. The arm starts with the plate
# 10 cm and 30° from its goal (0.6 m in front of the camera, its face turned 30°
# from the optical axis) and servoes its image to the one taught there (rendered
# and detected). The goal is oblique on purpose: seen face on, a tilt of the
# 8 cm marker square moves its image by ~a²θ/Z (0.002 px for 0.1°), far below
# what the detector resolves, and the final tilt is only known to ~0.1°; at 30°
# it foreshortens it by ~aθ sin 30°/Z, 0.03 px for 0.1°. The joint
# law is the direct q̇ = −λ Ĵ_s⁺ e (34.38) with Ĵ_s = −L̂ ᶜX_0 ⁰J(q) (34.37) and
# the camera's extrinsic ᶜX_0 calibrated from 12 rendered arm poses by OpenCV's
# calibrateRobotWorldHandEye; the trace has the joint-space margins 34.39/34.40.
# Variants: jacobian: pnp (ᶜX_N by PnP of the markers, 34.36), extrinsics:
# {source: model} or {error: …} (a coarse ᶜX_0), joint_law: twist.
diagram: arm_eye_to_hand
dynamics: kinematic
scheme: !IbvsPoints {interaction: current}
joint_law: direct
jacobian: extrinsic
extrinsics: {source: calibrated, calibration_poses: 12, calibration_spread_deg: 10.0}
gain: 2.0
period: 0.03333333333333333
max_steps: 400
stop_error: 1.0e-5
image_size: [640, 480]
fov_y_deg: 45.0
X_CM_desired: {translation: [0, 0, 0.6], rotation: !Rpy {deg: [210, 0, 0]}}
# 10 cm along (1, −1, 1)/√3 in C and 30° about that axis (in M) from the goal.
X_CM_initial: {translation: [0.057735027, -0.057735027, 0.65773503], rotation: !Rpy {deg: [-133.01525, 24.247785, -2.8074276]}}
