# Eye-in-hand IBVS with no calibration at all (the end of 34.9): the kinematic
# Viper 850 learns Ĵ_s of ṡ = J_s q̇ from its own joint motions and the detected
# disks — 24 periods of ± 0.01 rad probes of each joint, then Broyden's update
# once the joints have moved 0.03 rad since the last one (smaller motions change
# the rendered disks by less than their detection noise) — and applies
# q̇ = −λ Ĵ_s⁺ e: no intrinsics (here 20 % wrong), no depth, no hand-eye
# transform, no arm model. s* is taught (rendered at the goal).
diagram: arm_ibvs
dynamics: kinematic
joint_law: estimated
intrinsics_error: 0.2
scheme: !IbvsPoints {interaction: broyden, numerical: {amplitude: 1.0e-2, min_motion: 3.0e-2}}
gain: 3.0
period: 0.03333333333333333
max_steps: 900
# ‖e‖ in the normalised units of the wrong intrinsics: 2e-4 is ~0.05 px, the
# resolution of the disks' detection, below which ‖e‖ only flickers.
stop_error: 2.0e-4
image_size: [320, 240]
# 45° (f ≈ 290 px at 320×240, disks ~14 px across): the final pose is within ~0.01 mm /
# 0.01° of X_CO_desired. With 60° (f ≈ 208 px) the loop still converges but the
# detected image stops changing over a ~0.2 mm / 0.1° set of poses (tilt about x_C
# traded against translation along y_C), so the 0.1° test bound is not met reliably.
fov_y_deg: 45.0
# The camera at (−9, 7, −5) cm in the goal's camera frame (x right, y down, z along
# the optical axis: 5 cm farther from the plate), turned 40° about its optical axis
# and tilted by 4° and −3° about x and y; the arm's q there by inverse kinematics
# [rad].
q_initial: [0.14153788419716196, -1.3244218212895043, 3.003928965196089, -0.08590469783032283, 1.4795530559218, 0.8500781982050808]
# The plate's front face 5 mm above the floor under the ready camera, turned 180°
# about the vertical so that the ready pose sees it as RollPitchYaw(π, 0, 0).
X_WO: {translation: [0.48, 0.0, 0.005], rotation: !Rpy {deg: [0, 0, 180]}}
X_CO_desired: {translation: [0, 0, 0.55], rotation: !Rpy {deg: [180, 0, 0]}}
