# Kinematic eye-in-hand IBVS on the Viper 850 (diagrams/arm_ibvs.py): the wrist
# camera starts ~0.65 m above the plate, turned ~35° about its optical axis and a few
# cm off, and servoes to the plate centred and 0.55 m in front of it (teach by
# showing: s*, Z* are detected in an image rendered at the desired configuration).
diagram: arm_ibvs
interaction: current
gain: 3.0
period: 0.03333333333333333
max_steps: 300
stop_error: 1.0e-6
image_size: [320, 240]
# 45° (f ≈ 290 px at 320×240, disks ~14 px across): the final pose is within ~0.01 mm /
# 0.01° of X_CO_desired. With 60° (f ≈ 208 px) the loop still converges but the
# detected image stops changing over a ~0.2 mm / 0.1° set of poses (tilt about x_C
# traded against translation along y_C), so the 0.1° test bound is not met reliably.
fov_y_deg: 45.0
# VIPER850_Q_READY + (3, -4, 5, 2, -3, 35)° [rad].
q_initial: [0.05235987755982988, -1.6406094968746698, 3.2288591161895095, 0.03490658503988659, 1.5184364492350666, 0.6108652381980153]
# The plate's front face 5 mm above the floor under the ready camera, turned 180°
# about the vertical so that the ready pose sees it as RollPitchYaw(π, 0, 0).
X_WO: {translation: [0.48, 0.0, 0.005], rotation: !Rpy {deg: [0, 0, 180]}}
X_CO_desired: {translation: [0, 0, 0.55], rotation: !Rpy {deg: [180, 0, 0]}}
