# Faults in the rendered eye-in-hand loop (diagrams/arm_ibvs.py, ArmFaults of
# drake_vs/loops/fault_configs.py), the arm_ibvs.yaml demo on the kinematic arm:
# 0.5 px of image noise, each disk missed in 5 % of the frames, a third of the
# blue disk (P2) hidden at the goal by a dark box 5 cm in front of the plate, and
# measurements one frame (33 ms) late. The law rides through the frames with a
# missed disk (zero twist, features_lost for that sample); the noise keeps ‖e‖
# above stop_error, so the run ends max_steps near the occluder's biased pose.
diagram: arm_ibvs
dynamics: kinematic
scheme: !IbvsPoints {interaction: current}
gain: 3.0
period: 0.03333333333333333
max_steps: 150
stop_error: 1.0e-3
image_size: [320, 240]
fov_y_deg: 45.0
q_initial: [0.14153788419716196, -1.3244218212895043, 3.003928965196089, -0.08590469783032283, 1.4795530559218, 0.8500781982050808]
X_WO: {translation: [0.48, 0.0, 0.005], rotation: !Rpy {deg: [0, 0, 180]}}
X_CO_desired: {translation: [0, 0, 0.55], rotation: !Rpy {deg: [180, 0, 0]}}
faults:
  feature_noise_px: 0.5
  noise_seed: 3
  dropout_probability: 0.05
  occluded_disk: 2
  occluded_fraction: 0.33
  latency_frames: 1
