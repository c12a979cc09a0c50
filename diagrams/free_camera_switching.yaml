# The switching scheme (34.5.2): IBVS on the points until the PBVS Lyapunov function
# ½‖e_P‖² exceeds γ_P, then PBVS (ᶜt_o, θu) until ½‖s − s*‖² exceeds γ_I.
# A 160° turn about the optical axis (Fig. 34.14): ½θ² = 3.9 at the start, so
# IBVS starts, begins to retreat, and PBVS takes over.
diagram: free_camera
scheme: !Switching {gamma_I: 1.0, gamma_P: 4.0, interaction: current}
gain: 0.5
period: 0.04
max_steps: 1500
stop_error: 1.0e-6
target_points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
X_CO_initial: {translation: [0, 0, 0.75], rotation: !AngleAxis {angle_deg: 160, axis: [0, 0, 1]}}
X_CO_desired: {translation: [0, 0, 0.75]}
