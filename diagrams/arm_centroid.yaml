# A centring task on the rendered arm (34.9's comparison of the joint-space
# routes): s = the centroid of the plate's four disks (k = 2 < n = 6), from the
# demo start. The law's twist through J⁺ (joint_law: twist) moves the camera with
# the least ‖v_c‖; the direct law q̇ = −λ (L̂ J)⁺ e (joint_law: direct, 34.38)
# with the least ‖q̇‖. make bench compares their paths.
diagram: arm_ibvs
dynamics: kinematic
scheme: !Centroid {}
joint_law: direct
gain: 3.0
period: 0.03333333333333333
max_steps: 300
stop_error: 1.0e-4
image_size: [320, 240]
fov_y_deg: 45.0
q_initial: [0.14153788419716196, -1.3244218212895043, 3.003928965196089, -0.08590469783032283, 1.4795530559218, 0.8500781982050808]
X_WO: {translation: [0.48, 0.0, 0.005], rotation: !Rpy {deg: [0, 0, 180]}}
X_CO_desired: {translation: [0, 0, 0.55], rotation: !Rpy {deg: [180, 0, 0]}}
