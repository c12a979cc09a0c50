# The ellipse (x_g, y_g, n20, n11, n02) of a circle (34.2.7), fitted to 8 points of
# its rim (radius 0.05 m). Five features control five dof at a goal that sees the
# circle at 30° (fronto-parallel, L* has rank 3: the tilt shows only to second
# order). The start is turned about the circle's normal, a rotation its image does
# not see: the camera ends with the circle's centre and normal at the goal's and
# that turn kept.
diagram: free_camera
scheme: !IbvsEllipse {interaction: current}
gain: 0.5
period: 0.04
max_steps: 1000
stop_error: 1.0e-6
target_points: [[0.05, 0, 0], [0.035355339, 0.035355339, 0], [0, 0.05, 0], [-0.035355339, 0.035355339, 0], [-0.05, 0, 0], [-0.035355339, -0.035355339, 0], [0, -0.05, 0], [0.035355339, -0.035355339, 0]]
X_CO_initial: {translation: [0.06, -0.04, 0.7], rotation: !Rpy {deg: [15, 10, 30]}}
X_CO_desired: {translation: [0, 0, 0.5], rotation: !Rpy {deg: [30, 0, 0]}}
