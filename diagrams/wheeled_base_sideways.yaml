# A start that is the goal displaced 0.2 m sideways (the camera 0.5 m in front
# of the plate, looking parallel to its axis): a unicycle cannot move sideways,
# so the polar law manoeuvres (it backs up, turning, and comes back along the
# axis) while the pan joint keeps the plate in view. Ends converged. The test
# also runs this start with base_law: redundancy (the camera then moves
# straight to the goal while the base turns under it).
diagram: wheeled_base
base_law: polar
initial_camera: [-0.5, 0.2, 0.0]
goal_distance: 0.5
pan_gain: 3.0
period: 0.05
max_steps: 400
stop_error: 0.005
stop_heading_deg: 0.5
image_size: [320, 240]
fov_y_deg: 60.0
