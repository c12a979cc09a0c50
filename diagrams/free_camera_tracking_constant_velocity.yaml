# A target moving at a constant 2 cm/s across the optical axis (34.8), the camera
# starting at the goal: with the law's ∂ê/∂t = 0 (tracking: !NoCompensation {})
# the error settles at e = b/λ, b = −L ᶜV_O V_O (34.32 and the scalar model after
# it); any other tracking law drives it to zero. The run lasts `duration` and
# ends with status `tracking`; summary.json has the error over the last
# `steady_window` seconds.
diagram: free_camera
scheme: !IbvsPoints {interaction: current}
gain: 1.0
period: 0.04
target_points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
X_CO_initial: {translation: [0, 0, 0.75]}
X_CO_desired: {translation: [0, 0, 0.75]}
target: !ConstantVelocity {twist: [0.02, 0, 0, 0, 0, 0]}
tracking: !NoCompensation {}
duration: 20.0
steady_window: 2.0
