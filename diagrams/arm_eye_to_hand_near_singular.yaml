# Eye-to-hand near a wrist singularity (34.9's comparison of the joint-space
# routes): the fixed camera 0.6 m in front of the flange, which points forward
# along the forearm with joint 5 at 1° (joints 4 and 6 almost aligned), watches
# the markers' centroid (k = 2) and moves it 6 cm across the image, along the
# direction the singular J cannot rotate the tool. The direct law
# (joint_law: direct, 34.38) moves the joints little; the twist route
# (joint_law: twist) saturates the joint speeds. make bench compares them.
diagram: arm_eye_to_hand
dynamics: kinematic
scheme: !Centroid {}
joint_law: direct
jacobian: extrinsic
extrinsics: {source: model}
gain: 2.0
period: 0.03333333333333333
max_steps: 400
stop_error: 1.0e-4
image_size: [640, 480]
fov_y_deg: 45.0
X_WC: {translation: [1.2198873, 0, 0.77708522], rotation: !Rpy {deg: [-89, 0, 90]}}
q_initial: [0, -1.5707963, 3.1415927, 0, 0.017453293, 0]
X_CM_initial: {translation: [0, 0, 0.6], rotation: !Rpy {deg: [180, 0, 90]}}
X_CM_desired: {translation: [0.06, 0, 0.6], rotation: !Rpy {deg: [180, 0, 90]}}
