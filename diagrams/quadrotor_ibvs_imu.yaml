# The de-rotated quadrotor loop (quadrotor_ibvs.yaml) with a corrupted IMU:
# 0.2° of Gaussian noise on each attitude angle and a 1° bias on roll and pitch.
# The bias tilts the virtual camera, so the loop converges to where the tilted
# virtual camera sees the taught image: ~1.0 m · tan 1° = 17 mm off along each
# biased axis; the noise adds jitter. It never reaches stop_error: the run is
# the 30 s it is judged over.
diagram: quadrotor
scheme: !IbvsPoints {}
gain: 0.6
period: 0.03333333333333333
max_steps: 900
stop_error: 0.0
image_size: [320, 240]
fov_y_deg: 60.0
hover_height: 1.0
yaw_deg: 0.0
X_WB_initial: {translation: [0.5, 0.0, 1.53], rotation: !Rpy {deg: [0, 0, 30]}}
derotation: true
imu_noise_deg: 0.2
imu_bias_deg: [1.0, 1.0, 0.0]
imu_seed: 3
