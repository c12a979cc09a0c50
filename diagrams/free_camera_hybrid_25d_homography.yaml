# 2.5-D visual servoing (34.4.1) from the ViSP tutorial start, s = (x, y, log Z/Z*,
# θu) of the target's centre, with ᶜ*R_c and Z/Z* from the homography of the points.
diagram: free_camera
scheme: !Hybrid25dHomography {}
gain: 0.5
period: 0.04
max_steps: 1000
stop_error: 1.0e-6
target_points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
X_CO_initial: {translation: [0.15, -0.1, 1.0], rotation: !AngleAxis {angle_deg: 51.96152422706632, axis: [0.19245008972987526, -0.19245008972987526, 0.9622504486493763]}}
X_CO_desired: {translation: [0, 0, 0.75]}
