# The de-rotated quadrotor loop (quadrotor_ibvs.yaml) holding hover over the pad
# against a constant 0.5 N wind along x (6.6 % of its weight): the vehicle leans
# atan(0.5 / m g) = 3.76° into it, the de-rotated image (level virtual camera)
# is unchanged by the lean, and the outer loop keeps the camera centre over the
# goal; on the raw image (derotation: false) the lean shifts the image and the
# loop parks the vehicle ~1.0 m · tan 3.76° = 66 mm off to centre it.
diagram: quadrotor
scheme: !IbvsPoints {}
gain: 0.6
period: 0.03333333333333333
max_steps: 450
stop_error: 0.0
image_size: [320, 240]
fov_y_deg: 60.0
hover_height: 1.0
yaw_deg: 0.0
X_WB_initial: {translation: [0.0, 0.0, 1.03]}
derotation: true
wind_force: [0.5, 0.0, 0.0]
