# IBVS on polar coordinates of the points (34.4.3), current and mean L̂; 1500
# random starts (the batched engine).
name: free_camera_polar
scenario: free_camera_ibvs_polar.yaml
engine: batched
seed: 3443
runs: 1500
start: {roll_deg: [0, 180], tilt_deg: [0, 60], tilt_direction_deg: [0, 360], distance: [0.5, 2.0], distance_is_factor: true, lateral_m: [0, 0.3], lateral_direction_deg: [0, 360]}
variants:
  - {name: current, set: {scheme.interaction: current}}
  - {name: mean, set: {scheme.interaction: mean}}
