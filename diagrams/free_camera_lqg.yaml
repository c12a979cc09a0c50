# The ViSP tutorial start with 1 px of Gaussian noise on the measured points and
# the LQG law (34.5.1): a Kalman filter on the features, the LQR on L̂⁺ê with the
# R at which it is the proportional law at λ = 0.5. The run is judged on the true
# (noise-free) image error, traced beside the measured one; it never stops on
# ‖e‖ (the measured error stays at the noise), so it runs 60 s.
diagram: free_camera
scheme: !IbvsPoints {interaction: current}
gain: 0.5
law: !Lqg {measurement_noise_px: 1.0, process_noise_ratio: 1.0e-3}
period: 0.04
max_steps: 1500
stop_error: 0.0
target_points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
X_CO_initial: {translation: [0.15, -0.1, 1.0], rotation: !AngleAxis {angle_deg: 51.96152422706632, axis: [0.19245008972987526, -0.19245008972987526, 0.9622504486493763]}}
X_CO_desired: {translation: [0, 0, 0.75]}
feature_noise_px: 1.0
noise_seed: 5
