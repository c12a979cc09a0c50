# 2-1/2-D visual servo (34.4.1); 1500 random starts (the batched engine).
name: free_camera_hybrid_25d
scenario: free_camera_hybrid_25d.yaml
engine: batched
seed: 3441
runs: 1500
start: {roll_deg: [0, 180], tilt_deg: [0, 60], tilt_direction_deg: [0, 360], distance: [0.5, 2.0], distance_is_factor: true, lateral_m: [0, 0.3], lateral_direction_deg: [0, 360]}
