# PBVS (34.3) with the two error choices, t = ᶜt_o (PbvsCto) and t = ᶜ*t_c
# (PbvsCstarTc); 2000 random starts (the batched engine).
name: free_camera_pbvs
scenario: free_camera_pbvs_cto.yaml
engine: batched
seed: 343
runs: 2000
start: {roll_deg: [0, 180], tilt_deg: [0, 60], tilt_direction_deg: [0, 360], distance: [0.5, 2.0], distance_is_factor: true, lateral_m: [0, 0.3], lateral_direction_deg: [0, 360]}
variants:
  - {name: pbvs_cto, set: {scheme: !PbvsCto {}}}
  - {name: pbvs_cstar_tc, set: {scheme: !PbvsCstarTc {}}}
