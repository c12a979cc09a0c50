# A Viper 850 over a floor, looking down at the target plate (Drake model directives).
# Load with Parser.AddModels(...) after drake_vs.models.ConfigureParser(parser), or
# pydrake.multibody.parsing.LoadModelDirectives + ProcessModelDirectives.
# The arm starts in its "ready" pose (drake_vs.scenes.arm.VIPER850_Q_READY): the camera
# (viper850::camera_optical) is at (0.48, 0, 0.66) m looking straight down, 0.655 m above
# the plate's front face (frame O at z = 0.005, +Z_O up; the plate's back rests on the floor).
directives:
- add_model:
    name: floor
    file: package://drake_vs/floor.sdf
- add_weld:
    parent: world
    child: floor::floor
- add_model:
    name: viper850
    file: package://drake_vs/viper850.urdf
    default_joint_positions:
      joint1: [0.0]
      joint2: [-1.5707963267948966]
      joint3: [3.141592653589793]
      joint4: [0.0]
      joint5: [1.5707963267948966]
      joint6: [0.0]
- add_weld:
    parent: world
    child: viper850::base_link
- add_model:
    name: target_plate
    file: package://drake_vs/target_plate.sdf
- add_weld:
    parent: world
    child: target_plate::plate
    X_PC:
      translation: [0.48, 0.0, 0.005]  # the plate's back face on the floor
