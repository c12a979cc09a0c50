# IBVS on the image lines (ρ, θ) of the square's four edges (34.2.7).
diagram: free_camera
scheme: !IbvsLines {interaction: current}
gain: 0.5
period: 0.04
max_steps: 1000
stop_error: 1.0e-6
target_points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
X_CO_initial: {translation: [0.15, -0.1, 1.0], rotation: !AngleAxis {angle_deg: 51.96152422706632, axis: [0.19245008972987526, -0.19245008972987526, 0.9622504486493763]}}
X_CO_desired: {translation: [0, 0, 0.75]}
