# A target swinging ±2 cm across the optical axis at 0.5 Hz (the chapter's
# periodic heart and breathing motion [68]), followed by the Kalman filter's
# feed-forward: its constant-velocity model lags a b that changes, so an RMS
# error remains (a fraction of the uncompensated one).
diagram: free_camera
scheme: !IbvsPoints {interaction: current}
gain: 1.0
period: 0.04
target_points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
X_CO_initial: {translation: [0, 0, 0.75]}
X_CO_desired: {translation: [0, 0, 0.75]}
target: !Sinusoid {amplitude: [0.02, 0, 0, 0, 0, 0], frequency_hz: 0.5}
tracking: !Kalman {measurement_noise_px: 0.5, acceleration_noise: 0.5}
duration: 20.0
steady_window: 4.0
