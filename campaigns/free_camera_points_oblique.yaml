# IBVS on four points with the goal seen 30° obliquely (the goal of
# diagrams/free_camera_fig34_6_local_minimum.yaml): the local-minimum census of
# 34.2.4 / Fig. 34.6. The mirror of the goal's tilt (~68° of tilt away) holds a
# minimum of ‖e‖ with e ≠ 0; the starts reach past it (tilt up to 85°).
name: free_camera_points_oblique
scenario: free_camera_fig34_6_local_minimum.yaml
engine: batched
seed: 346
runs: 2000
start: {roll_deg: [0, 90], tilt_deg: [0, 85], tilt_direction_deg: [0, 360], distance: [0.7, 1.5], distance_is_factor: true, lateral_m: [0, 0.15], lateral_direction_deg: [0, 360]}
variants:
  - {name: current, set: {scheme.interaction: current}}
  - {name: desired, set: {scheme.interaction: desired}}
  - {name: mean, set: {scheme.interaction: mean}}
