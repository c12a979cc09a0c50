# The wheeled base of 34.10 parks its mast camera 0.5 m in front of the vertical
# target plate, on its axis and looking at it, from 1.5 m away and 40° off the
# plate's axis (the camera looking at the plate), with the polar law (PBVS of
# the base pose from PnP of the rendered disks; discontinuous at the goal, as
# Brockett's condition requires) while the pan joint keeps the plate in view
# (pan_gain; with pan_gain: 0.0 the plate leaves the image and the run ends
# features_lost). Ends converged: camera within 5 mm and 0.5° (estimated).
diagram: wheeled_base
base_law: polar
initial_camera: [-1.1490666646784670, 0.9641814145298089, -40.0]
goal_distance: 0.5
polar_gains: [1.0, 3.0, -1.0]
pan_gain: 3.0
park_radius: 0.003
gain: 1.0
period: 0.05
max_steps: 400
stop_error: 0.005
stop_heading_deg: 0.5
pan_offset: 0.2
mast_height: 0.6
image_size: [320, 240]
fov_y_deg: 60.0
