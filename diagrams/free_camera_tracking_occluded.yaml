# The constant-velocity target of free_camera_tracking_constant_velocity.yaml,
# tracked with the Kalman feed-forward, with its point 0 hidden for one second
# mid-run: the features are lost meanwhile (zero twist, status features_lost in
# the trace), the filter only predicts, and the loop takes the target back when
# the point reappears; the run goes on to its end (status tracking).
diagram: free_camera
scheme: !IbvsPoints {interaction: current}
gain: 1.0
period: 0.04
target_points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
X_CO_initial: {translation: [0, 0, 0.75]}
X_CO_desired: {translation: [0, 0, 0.75]}
target: !ConstantVelocity {twist: [0.02, 0, 0, 0, 0, 0]}
tracking: !Kalman {measurement_noise_px: 0.5, acceleration_noise: 0.5}
occlusion: {start: 8.0, duration: 1.0, points: [0]}
duration: 20.0
steady_window: 2.0
