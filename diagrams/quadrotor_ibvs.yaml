# A quadrotor servoing over the landing pad with its downward camera (34.10,
# [71]): IBVS on the pad's four disks seen by a level virtual camera (the image
# de-rotated by the IMU's roll and pitch), its L̂ restricted to the vehicle's
# (v, ω_z), commanding the inner loop's velocity and yaw-rate reference (an LQR
# about hover). The goal: the camera 1.0 m above the pad's centre at yaw 0 (s*
# taught: rendered and detected there). The start: 0.5 m higher, 0.5 m off and
# turned 30°. derotation: false is the naive loop on the raw image.
diagram: quadrotor
scheme: !IbvsPoints {}
gain: 0.6
period: 0.03333333333333333
max_steps: 900
stop_error: 1.0e-4
image_size: [320, 240]
fov_y_deg: 60.0
hover_height: 1.0
yaw_deg: 0.0
X_WB_initial: {translation: [0.5, 0.0, 1.53], rotation: !Rpy {deg: [0, 0, 30]}}
derotation: true
