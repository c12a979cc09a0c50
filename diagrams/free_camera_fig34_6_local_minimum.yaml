# Fig. 34.6: IBVS with L̂ = L_e (34.2.2) attracted to a local minimum, e ≠ 0 with
# L̂⁺e = 0 (34.2.4), so v_c → 0 away from the goal. The chapter gives no numbers;
# this start was found by solving L_eᵀ e = 0 for the camera pose (the critical
# points of ‖e‖²) with the goal viewed 30° obliquely, and checked with the
# free-camera loop. The minimum is the goal's mirror image: the plate seen tilted
# ~38° the other way, where ‖e‖ ≈ 0.068 and no camera motion reduces it. From the
# same start L̂ = L_e* and the mean converge (tests/test_diagram_free_camera_local_minimum.py).
diagram: free_camera
scheme: !IbvsPoints {interaction: current}
gain: 0.5
period: 0.04
max_steps: 1500
stop_error: 1.0e-6
target_points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
X_CO_initial: {translation: [0.15, 0.03, 0.63], rotation: !Rpy {deg: [1.0, 42.0, -20.0]}}
X_CO_desired: {translation: [0.111, 0.035, 0.581], rotation: !Rpy {deg: [-2.3, -30.1, -8.4]}}
