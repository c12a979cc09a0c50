# Fig. 34.14's case: a 160° rotation about the optical axis, scheme hybrid_25d.
diagram: free_camera
scheme: !Hybrid25d {}
gain: 0.5
period: 0.04
max_steps: 1500
stop_error: 1.0e-6
target_points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
X_CO_initial: {translation: [0, 0, 0.75], rotation: !AngleAxis {angle_deg: 160, axis: [0, 0, 1]}}
X_CO_desired: {translation: [0, 0, 0.75]}
