# The ViSP tutorial start with L̂ learned from motion (34.2.9): 24 periods of
# probing (± 1 mm / 1 mrad along each twist axis, there and back: L̂ = B A⁺,
# 34.18, from central differences), then Broyden's update every period.
diagram: free_camera
scheme: !IbvsPoints {interaction: broyden, numerical: {initial: probing, pattern: symmetric, amplitude: 1.0e-3, num_probes: 6}}
gain: 0.5
period: 0.04
max_steps: 1000
stop_error: 1.0e-6
target_points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
X_CO_initial: {translation: [0.15, -0.1, 1.0], rotation: !AngleAxis {angle_deg: 51.96152422706632, axis: [0.19245008972987526, -0.19245008972987526, 0.9622504486493763]}}
X_CO_desired: {translation: [0, 0, 0.75]}
