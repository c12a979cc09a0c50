# Switching between IBVS and PBVS (34.5.2); 300 random starts through the Drake
# loop (the batched engine does not cover it).
name: free_camera_switching
scenario: free_camera_switching.yaml
engine: diagram
seed: 3452
runs: 300
start: {roll_deg: [0, 180], tilt_deg: [0, 60], tilt_direction_deg: [0, 360], distance: [0.5, 2.0], distance_is_factor: true, lateral_m: [0, 0.3], lateral_direction_deg: [0, 360]}
