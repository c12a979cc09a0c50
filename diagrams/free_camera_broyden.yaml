# The ViSP tutorial start with L̂ learned online by Broyden's update (34.2.9),
# L̂ ← L̂ + α (Δs − L̂Δv) Δvᵀ/(ΔvᵀΔv), from a coarse guess: L at the start pose with
# every depth doubled. No depth is measured after that.
diagram: free_camera
scheme: !IbvsPoints {interaction: broyden, numerical: {initial: initial_pose, depth_scale: 2.0}}
gain: 0.5
period: 0.04
max_steps: 1000
stop_error: 1.0e-6
target_points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
X_CO_initial: {translation: [0.15, -0.1, 1.0], rotation: !AngleAxis {angle_deg: 51.96152422706632, axis: [0.19245008972987526, -0.19245008972987526, 0.9622504486493763]}}
X_CO_desired: {translation: [0, 0, 0.75]}
