# IBVS on (uZ, vZ, Z) of each point [41], normalised: the points in the camera
# frame (in pixels the least-squares weighting has local minima for planar targets).
diagram: free_camera
scheme: !IbvsUvz {interaction: current}
gain: 0.5
period: 0.04
max_steps: 1500
stop_error: 1.0e-6
target_points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
X_CO_initial: {translation: [0.15, -0.1, 1.0], rotation: !AngleAxis {angle_deg: 51.96152422706632, axis: [0.19245008972987526, -0.19245008972987526, 0.9622504486493763]}}
X_CO_desired: {translation: [0, 0, 0.75]}
