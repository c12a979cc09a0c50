# The ViSP tutorial start (free_camera_tutorial.yaml, θu = (10°, −10°, 50°)) with
# L̂ = L_e* (34.2.2): the system converges despite the large displacement, but
# the image paths are curved and the camera's 3-D path is the farthest from a
# straight line of the three choices (Fig. 34.2).
diagram: free_camera
scheme: !IbvsPoints {interaction: desired}
gain: 0.5
period: 0.04
max_steps: 1000
stop_error: 1.0e-6
target_points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
X_CO_initial: {translation: [0.15, -0.1, 1.0], rotation: !AngleAxis {angle_deg: 51.96152422706632, axis: [0.19245008972987526, -0.19245008972987526, 0.9622504486493763]}}
X_CO_desired: {translation: [0, 0, 0.75]}
