# Gaze control of a target swinging back and forth (Handbook ch. 34, Fig. 34.16;
# 34.8, the periodic motions of [68]): the plate, 2 m in front of the pan-tilt
# head, sways ±0.4 m sideways and ±0.2 m up and down at 0.25 Hz for 8 s while the
# head keeps its disks' centroid at the image centre (joint_law: direct, 34.38).
# Its image accelerates, so the lag left by !NoCompensation changes over a
# period and an !Integral law (made for constant velocities) lags too; the
# finite-difference, Kalman and known-twist feed-forwards ∂ê/∂t follow it
# (steady_pixel_error_rms in summary.json).
diagram: pan_tilt
scheme: !Centroid {}
gain: 2.0
period: 0.05
q_initial: [0.0, 0.0]
X_WO:
  translation: [2.05, 0.0, 1.2]
  rotation: !Rpy {deg: [90.0, 0.0, -90.0]}
target: !Sinusoid
  amplitude: [0.4, 0.2, 0.0, 0.0, 0.0, 0.0]
  frequency_hz: 0.25
  phase_deg: 0.0
tracking: !Kalman {}
duration: 8.0
steady_window: 4.0
