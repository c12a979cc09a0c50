# The ViSP tutorial start with ViSP's adaptive gain (34.5.1): λ(‖e‖∞) from λ∞ = 0.4 far from
# the goal to λ0 = 4 near it (slope −30 at 0), as in ViSP's tutorial-ibvs-4pts.
diagram: free_camera
scheme: !IbvsPoints {interaction: current}
gain: !Adaptive {gain_at_zero: 4.0, gain_at_infinity: 0.4, slope_at_zero: 30.0}
period: 0.04
max_steps: 1000
stop_error: 1.0e-6
target_points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
X_CO_initial: {translation: [0.15, -0.1, 1.0], rotation: !AngleAxis {angle_deg: 51.96152422706632, axis: [0.19245008972987526, -0.19245008972987526, 0.9622504486493763]}}
X_CO_desired: {translation: [0, 0, 0.75]}
