# Section 34.2.3: a pure 180° rotation about the optical axis (Fig. 34.5).
diagram: free_camera
scheme: !IbvsPoints {interaction: mean}
gain: 0.5
period: 0.04
max_steps: 1000
stop_error: 1.0e-6
target_points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
X_CO_initial: {translation: [0, 0, 0.75], rotation: !AngleAxis {angle_deg: 180, axis: [0, 0, 1]}}
X_CO_desired: {translation: [0, 0, 0.75]}
