# IBVS on four points (34.2.1–34.2.3): the three L̂ of 34.2.2 (current, desired,
# mean), each with the fixed gain and ViSP's adaptive one; 2000 random starts
# over 34.2.4's neighbourhood, each run once per variant (the batched engine).
name: free_camera_points
scenario: free_camera_tutorial.yaml
engine: batched
seed: 342
runs: 2000
start: {roll_deg: [0, 180], tilt_deg: [0, 60], tilt_direction_deg: [0, 360], distance: [0.5, 2.0], distance_is_factor: true, lateral_m: [0, 0.3], lateral_direction_deg: [0, 360]}
variants:
  - {name: current, set: {scheme.interaction: current}}
  - {name: desired, set: {scheme.interaction: desired}}
  - {name: mean, set: {scheme.interaction: mean}}
  - {name: current_adaptive, set: {scheme.interaction: current, gain: !Adaptive {gain_at_zero: 4.0, gain_at_infinity: 0.4, slope_at_zero: 30.0}}}
  - {name: desired_adaptive, set: {scheme.interaction: desired, gain: !Adaptive {gain_at_zero: 4.0, gain_at_infinity: 0.4, slope_at_zero: 30.0}}}
  - {name: mean_adaptive, set: {scheme.interaction: mean, gain: !Adaptive {gain_at_zero: 4.0, gain_at_infinity: 0.4, slope_at_zero: 30.0}}}
