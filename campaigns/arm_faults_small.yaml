# arm_faults.yaml in small (tests/test_campaigns_arm_faults.py): the demo's start,
# one run per fault level, 120 samples.
name: arm_faults_small
scenario: arm_ibvs.yaml
engine: diagram
seed: 349
runs: 1
chunk_size: 2
variants:
  - {name: kinematic, set: {dynamics: kinematic, max_steps: 120}}
faults:
  - {name: none}
  - {name: noise_1px, set: {faults.feature_noise_px: 1.0}}
  - {name: intrinsics_10pct, intrinsics_error: 0.1}
  - {name: hand_eye_3mm_1deg, camera_mount_error_mm: 3.0, camera_mount_error_deg: 1.0}
  - {name: dropout_5pct, set: {faults.dropout_probability: 0.05}}
  - {name: occluded_disk_30pct, set: {faults.occluded_disk: 0, faults.occluded_fraction: 0.3}}
  - {name: latency_1frame, set: {faults.latency_frames: 1}}
