# The naive contrast of quadrotor_ibvs.yaml (34.10): the same outer loop (IBVS on
# the pad's four disks, L̂ restricted to (v, ω_z), the inner loop's velocity
# reference) on the RAW image features, the camera tilting with the body. The
# attitude change that accelerates the vehicle moves the features first, so the
# error grows before the vehicle moves; make bench and the tests compare it with
# the de-rotated loop. Goal and start as in quadrotor_ibvs.yaml.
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
derotation: false
