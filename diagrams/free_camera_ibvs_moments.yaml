# Image moments (x_g, y_g, area, α) of a planar rectangle (34.2.7). Four features
# control four dof: the start is parallel to the target (moved and turned 40° about
# the optical axis), the case they can reach. A square would leave α undefined.
diagram: free_camera
scheme: !IbvsMoments {interaction: current}
gain: 0.5
period: 0.04
max_steps: 1000
stop_error: 1.0e-6
target_points: [[-0.12, -0.06, 0], [0.12, -0.06, 0], [0.12, 0.06, 0], [-0.12, 0.06, 0]]
X_CO_initial: {translation: [0.08, -0.05, 1.0], rotation: !AngleAxis {angle_deg: 40, axis: [0, 0, 1]}}
X_CO_desired: {translation: [0, 0, 0.75]}
