# The wheeled base of 34.10 with its pan axis 0.2 m ahead of the wheel axle
# (d ≠ 0: det J = d): the redundancy law (v, ω, q̇_pan) = −λ J⁻¹ e controls the
# camera's planar pose (x, y, heading) like a free-flying planar camera, from
# PnP of the rendered disks, while the base's own heading is left free. The same
# start as wheeled_base_polar.yaml: 1.5 m away, 40° off the plate's axis. Ends
# converged: camera within 5 mm and 0.5° (estimated) of 0.5 m in front of the
# plate, on its axis, looking at it.
diagram: wheeled_base
base_law: redundancy
initial_camera: [-1.1490666646784670, 0.9641814145298089, -40.0]
goal_distance: 0.5
gain: 1.0
period: 0.05
max_steps: 400
stop_error: 0.005
stop_heading_deg: 0.5
pan_offset: 0.2
mast_height: 0.6
image_size: [320, 240]
fov_y_deg: 60.0
