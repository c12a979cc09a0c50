# A target too fast for the camera: 0.5 m/s across the optical axis with a speed
# limit of 0.2 m/s on the camera. It leaves the image after ~1 s; the law then
# holds a zero twist (features lost) and after max_lost_s the run ends with status
# features_lost, saying which points were lost.
diagram: free_camera
scheme: !IbvsPoints {interaction: current}
gain: 1.0
period: 0.04
target_points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
X_CO_initial: {translation: [0, 0, 0.75]}
X_CO_desired: {translation: [0, 0, 0.75]}
max_linear_speed: 0.2
target: !ConstantVelocity {twist: [0.5, 0, 0, 0, 0, 0]}
tracking: !FiniteDifference {}
duration: 10.0
steady_window: 1.0
max_lost_s: 0.5
