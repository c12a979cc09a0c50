# The centring task near a wrist singularity: joint 5 at 1° (joints 4 and 6
# almost aligned; σ_min(J) ≈ 0.005), the camera looking forward at a vertical
# plate 0.6 m away whose centroid is 0.1 m off-centre, in the direction the
# singular J cannot rotate the camera. J_s = L̂ J (2×6) is regular there, so the
# direct law (joint_law: direct, 34.38) moves the joints little; the twist route
# (joint_law: twist) asks J⁺ for a twist along the lost direction and saturates
# the joints' velocity limits. make bench compares them.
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
q_initial: [0.0, -1.5707963267948966, 3.141592653589793, 0.0, 0.017453292519943295, 0.0]
X_WO: {translation: [1.209889, 0.1, 0.77726], rotation: !Rpy {deg: [0, 89, 180]}}
X_CO_desired: {translation: [0, 0, 0.6], rotation: !Rpy {deg: [180, 0, 0]}}
