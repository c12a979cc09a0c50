# Faults on the rendered eye-in-hand arm (diagrams/arm_ibvs.py, kinematic,
# 320×240): feature noise, intrinsics error, hand-eye error, dropout, partial
# occlusion of a disk, a frame of latency; 40 starts near the demo's, each run
# once per level. The final pose error per level is in faults.md / faults.png.
name: arm_faults
scenario: arm_ibvs.yaml
engine: diagram
seed: 349
runs: 40
start: {roll_deg: [-40, 40], tilt_deg: [0, 8], tilt_direction_deg: [0, 360], distance: [0.9, 1.2], distance_is_factor: true, lateral_m: [0, 0.05], lateral_direction_deg: [0, 360]}
variants:
  - {name: kinematic, set: {dynamics: kinematic, max_steps: 200}}
faults:
  - {name: none}
  - {name: noise_0.5px, set: {faults.feature_noise_px: 0.5}}
  - {name: noise_1px, set: {faults.feature_noise_px: 1.0}}
  - {name: noise_2px, set: {faults.feature_noise_px: 2.0}}
  - {name: intrinsics_10pct, intrinsics_error: 0.1}
  - {name: hand_eye_1mm_0.5deg, camera_mount_error_mm: 1.0, camera_mount_error_deg: 0.5}
  - {name: hand_eye_3mm_1deg, camera_mount_error_mm: 3.0, camera_mount_error_deg: 1.0}
  - {name: hand_eye_5mm_2deg, camera_mount_error_mm: 5.0, camera_mount_error_deg: 2.0}
  - {name: dropout_5pct, set: {faults.dropout_probability: 0.05}}
  - {name: occluded_disk_30pct, set: {faults.occluded_disk: 0, faults.occluded_fraction: 0.3}}
  - {name: latency_1frame, set: {faults.latency_frames: 1}}
