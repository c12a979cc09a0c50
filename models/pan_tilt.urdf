<?xml version="1.0"?>
<!--
  A 2-dof pan-tilt head carrying a camera, for drake_vs (package://drake_vs/pan_tilt.urdf):
  the gaze-control robot of the Handbook of Robotics, ch. 34 (Fig. 34.16), with
  J_s = L_s cX_N J(q) (34.34-34.35). Primitive geometry.

  FRAMES AND JOINTS (all lengths in metres):
    base_link  the base; its frame B is on the floor of the base cylinder, +z_B up.
               Meant to be welded to the world by the user
               (drake_vs.scenes.pan_tilt.AddPanTilt).
    pan        revolute, base_link -> pan_link, origin (0, 0, 0.07) in B (the top of
               the base), axis +z_B (vertical). q_pan > 0 turns the camera to the
               left (counter-clockwise seen from above). Limits +-170 deg
               (+-2.967 rad), 2.0 rad/s, 4 N m.
    tilt       revolute, pan_link -> tilt_link, origin (0, 0, 0.13) in pan_link
               (the tilt axis is 0.20 m above B), axis (0, -1, 0): horizontal.
               q_tilt > 0 TILTS THE CAMERA UP (the optical axis rises toward +z_B),
               q_tilt < 0 tilts it down; -pi/2 looks straight down. Limits
               -90 deg .. +30 deg (-1.5708 .. 0.5236 rad), 2.0 rad/s, 3 N m.
  At q = 0 the frames of pan_link and tilt_link are parallel to B and the camera
  looks horizontally along +x_B.

  CAMERA: frame camera_optical on tilt_link at xyz = (0.05, 0, 0) (the front of the
  lens, 0.05 m in front of the tilt axis), rpy = (-pi/2, 0, -pi/2), Drake's camera
  convention: +Z_C (optical axis, forward) = +x_tilt, +X_C (right in the image) =
  -y_tilt, +Y_C (down in the image) = -z_tilt. So at q = 0 the camera is at
  (0.05, 0, 0.20) in B and a point (2, 0, 0.20) of B is at the image centre.
  The forward direction of the optical axis in B is
  (cos q_tilt cos q_pan, cos q_tilt sin q_pan, sin q_tilt).

  GEOMETRY: a base cylinder (r 0.06, 0.07 high), a yoke on pan_link (a plate and two
  arms either side of the camera), a camera box (0.08 x 0.10 x 0.06) with a lens on
  tilt_link. Inertias are those of the solid primitives (composite ones computed
  about each link's centre of mass). The links never collide with one another
  (drake:collision_filter_group).
-->
<robot name="pan_tilt" xmlns:drake="http://drake.mit.edu">

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.00261667" ixy="0" ixz="0" iyy="0.00261667" iyz="0" izz="0.0036"/>
    </inertial>
    <visual name="base_link_visual">
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.07"/></geometry>
      <material><color rgba="0.25 0.27 0.30 1"/></material>
    </visual>
    <collision name="base_link_collision">
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.07"/></geometry>
    </collision>
  </link>

  <!-- The yoke: a plate (0.14 x 0.16 x 0.02, 0.3 kg) and two arms
       (0.03 x 0.02 x 0.14, 0.15 kg each, z 0.02 .. 0.16) at y = +-0.065. -->
  <link name="pan_link">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0033775" ixy="0" ixz="0" iyy="0.0019725" iyz="0" izz="0.00243"/>
    </inertial>
    <visual name="pan_link_visual_plate">
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.14 0.16 0.02"/></geometry>
      <material><color rgba="0.85 0.86 0.88 1"/></material>
    </visual>
    <collision name="pan_link_collision_plate">
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.14 0.16 0.02"/></geometry>
    </collision>
    <visual name="pan_link_visual_left_arm">
      <origin xyz="0 0.065 0.09" rpy="0 0 0"/>
      <geometry><box size="0.03 0.02 0.14"/></geometry>
      <material><color rgba="0.85 0.86 0.88 1"/></material>
    </visual>
    <collision name="pan_link_collision_left_arm">
      <origin xyz="0 0.065 0.09" rpy="0 0 0"/>
      <geometry><box size="0.03 0.02 0.14"/></geometry>
    </collision>
    <visual name="pan_link_visual_right_arm">
      <origin xyz="0 -0.065 0.09" rpy="0 0 0"/>
      <geometry><box size="0.03 0.02 0.14"/></geometry>
      <material><color rgba="0.85 0.86 0.88 1"/></material>
    </visual>
    <collision name="pan_link_collision_right_arm">
      <origin xyz="0 -0.065 0.09" rpy="0 0 0"/>
      <geometry><box size="0.03 0.02 0.14"/></geometry>
    </collision>
  </link>

  <!-- The camera: a box (0.08 x 0.10 x 0.06, 0.35 kg) centred on the tilt axis and a
       lens (r 0.02, 0.01 long, 0.05 kg) on its front face, x 0.04 .. 0.05. -->
  <link name="tilt_link">
    <inertial>
      <origin xyz="0.005625 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00040667" ixy="0" ixz="0" iyy="0.00038568" iyz="0" izz="0.00057234"/>
    </inertial>
    <visual name="tilt_link_visual_body">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.10 0.06"/></geometry>
      <material><color rgba="0.12 0.12 0.14 1"/></material>
    </visual>
    <collision name="tilt_link_collision_body">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.10 0.06"/></geometry>
    </collision>
    <visual name="tilt_link_visual_lens">
      <origin xyz="0.045 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.01"/></geometry>
      <material><color rgba="0.05 0.05 0.05 1"/></material>
    </visual>
  </link>

  <joint name="pan" type="revolute">
    <parent link="base_link"/>
    <child link="pan_link"/>
    <origin xyz="0 0 0.07" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="2.0" effort="4.0"/>
  </joint>

  <!-- Axis -y: q_tilt > 0 tilts the camera UP, q_tilt < 0 down. -->
  <joint name="tilt" type="revolute">
    <parent link="pan_link"/>
    <child link="tilt_link"/>
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5707963267948966" upper="0.5235987755982988" velocity="2.0" effort="3.0"/>
  </joint>

  <transmission name="pan_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="pan">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="pan_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="tilt_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="tilt">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="tilt_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>

  <!-- Camera mount: +Z_C = +x_tilt (forward), +X_C = -y_tilt (right), +Y_C = -z_tilt
       (down), 0.05 m in front of the tilt axis. -->
  <frame name="camera_optical" link="tilt_link" xyz="0.05 0 0"
         rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  <!-- The head's links never collide with one another. -->
  <drake:collision_filter_group name="pan_tilt_links">
    <drake:member link="base_link"/>
    <drake:member link="pan_link"/>
    <drake:member link="tilt_link"/>
    <drake:ignored_collision_filter_group name="pan_tilt_links"/>
  </drake:collision_filter_group>
</robot>
