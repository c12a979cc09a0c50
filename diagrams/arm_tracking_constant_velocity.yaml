# The rendered arm (diagrams/arm_ibvs.py, the dynamic plant) servoing on a plate
# that slides along the floor at 2 cm/s (34.8): the rendered plate moves, the
# detector measures it with its own noise, and the law's ∂ê/∂t comes from the
# scenario's tracking law (here the Kalman filter's feed-forward; make bench
# compares them all). The path stays inside the arm's reach and joint-velocity
# limits (checked at build time). The run lasts 8 s and ends with status
# tracking; the error is reported over the last 2 s.
diagram: arm_ibvs
dynamics: dynamic
time_step: 2.0e-3
scheme: !IbvsPoints {interaction: current}
gain: 3.0
period: 0.03333333333333333
stop_error: 1.0e-6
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
target: !ConstantVelocity {twist: [0.02, 0, 0, 0, 0, 0]}
tracking: !Kalman {measurement_noise_px: 0.5, acceleration_noise: 0.5}
duration: 8.0
steady_window: 2.0
