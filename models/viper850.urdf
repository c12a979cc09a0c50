<?xml version="1.0"?>
<!--
  Adept Viper 850 (6-dof), primitive geometry, for drake_vs (package://drake_vs/viper850.urdf).

  KINEMATICS: standard Denavit-Hartenberg. DH step i (i = 1..6):
      0T6(q) = prod_i  Rot_z(q_i + theta0_i) Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i)

      joint |   d_i [m] |   a_i [m] | alpha_i | theta0_i
      ======+===========+===========+=========+=========
        1   |   0.335   |   0.075   |  -pi/2  |    0
        2   |   0       |   0.365   |   0     |    0
        3   |   0       |   0.090   |  -pi/2  |   pi
        4   |   0.405   |   0       |  +pi/2  |    0
        5   |   0       |   0       |  -pi/2  |    0
        6   |   0.080   |   0       |   0     |   pi

  The joint angles q are ViSP's vpViper850 joint coordinates (same zero, same signs;
  0T6 equals vpViper::get_fMe with eMc = I), so the Viper joint limits below are the
  real robot's:
      q1 +-170 deg, q2 -190..45 deg, q3 -29..256 deg, q4 +-190, q5 +-120, q6 +-360 deg.
  q = 0: upper arm horizontal, pointing forward (+x of base_link); forearm vertical,
  pointing up (elbow bent 90 deg); flange (z6) pointing up, x6 = +x, y6 = +y of the
  base. Wrist centre at (a1 + a2 - a3, 0, d1 + d4) = (0.35, 0, 0.74) m, flange at
  (0.35, 0, 0.82) m. q2 = -90 deg makes the upper arm vertical; q3 = 90 deg makes the
  arm straight; q = (0, -90, 180, 0, 90, 0) deg is the "ready" pose: upper arm up,
  forearm forward, flange pointing straight down.

  FIXED TRANSFORMS: none. base_link's frame IS the DH base frame 0 and link6's frame
  IS the DH frame 6 (the flange: origin on the flange face, z6 out of the flange), so
  X_{base_link,link6}(q) = 0T6(q) exactly.
  Construction: Trans_z(d_i) commutes with Rot_z(q_i), so joint i's <origin> (in the
  frame of link i-1) is
      Trans_x(a_{i-1}) Rot_x(alpha_{i-1}) Rot_z(theta0_i) Trans_z(d_i)     (a_0 = alpha_0 = 0)
  with axis z, and link i's frame is DH frame i times (Trans_x(a_i) Rot_x(alpha_i))^-1:
  its z axis is joint i's axis. (a_6 = alpha_6 = 0, hence link6 = DH frame 6.)

  CAMERA: frame camera_optical on link6 at xyz = (0, 0, 0.05) (the front of the camera
  body), rpy = 0: +Z_C = +z6 (out of the lens, along the flange's outward axis),
  +X_C = x6, +Y_C = y6 (Drake camera convention: X right, Y down in the image).

  Inertias are those of the solid primitives of each link (mass shared by volume).
  MOTORS: every actuator has a rotor inertia of 5e-6 kg m^2 behind a 100:1 reduction,
  a reflected inertia of 0.05 kg m^2 on its joint (an arm of this class has harmonic
  drives of ratio ~100; the value is typical, not the Viper's datasheet). Without it
  the wrist's links (izz ~ 1.6e-4 kg m^2) under the station's stiff joint PD
  (kp = 4000 N m/rad) make the discrete plant's SAP solver fail to converge as soon
  as the arm comes to rest on a target that is not exactly its initial state.
  Self-collisions between arm links are filtered (drake:collision_filter_group);
  base_link is meant to be welded to the world by the user (drake_vs.scenes.arm.AddViper850).
  Generated once from the DH table; edit the table and the origins together.
-->
<robot name="viper850" xmlns:drake="http://drake.mit.edu">

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="12.0"/>
      <inertia ixx="0.0763" ixy="0" ixz="0" iyy="0.0763" iyz="0" izz="0.0726"/>
    </inertial>
    <visual name="base_link_visual_0">
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.11" length="0.2"/></geometry>
      <material><color rgba="0.25 0.27 0.30 1"/></material>
    </visual>
    <collision name="base_link_collision_0">
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.11" length="0.2"/></geometry>
    </collision>
  </link>

  <link name="link1">
    <inertial>
      <origin xyz="0.040171397965 0 -0.031345741832" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.0260798" ixy="0" ixz="-0.00629601" iyy="0.0279145" iyz="0" izz="0.0280765"/>
    </inertial>
    <visual name="link1_visual_0">
      <origin xyz="0 0 -0.0675" rpy="0 0 0"/>
      <geometry><cylinder radius="0.085" length="0.135"/></geometry>
      <material><color rgba="0.85 0.86 0.88 1"/></material>
    </visual>
    <collision name="link1_collision_0">
      <origin xyz="0 0 -0.0675" rpy="0 0 0"/>
      <geometry><cylinder radius="0.085" length="0.135"/></geometry>
    </collision>
    <visual name="link1_visual_1">
      <origin xyz="0.075 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.075" length="0.2"/></geometry>
      <material><color rgba="0.85 0.86 0.88 1"/></material>
    </visual>
    <collision name="link1_collision_1">
      <origin xyz="0.075 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.075" length="0.2"/></geometry>
    </collision>
  </link>

  <link name="link2">
    <inertial>
      <origin xyz="0.252504627736 0 0" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.00886466" ixy="0" ixz="0" iyy="0.0662548" iyz="0" izz="0.0636005"/>
    </inertial>
    <visual name="link2_visual_0">
      <origin xyz="0.1825 0 0" rpy="0 0 0"/>
      <geometry><box size="0.365 0.085 0.11"/></geometry>
      <material><color rgba="0.95 0.55 0.15 1"/></material>
    </visual>
    <collision name="link2_collision_0">
      <origin xyz="0.1825 0 0" rpy="0 0 0"/>
      <geometry><box size="0.365 0.085 0.11"/></geometry>
    </collision>
    <visual name="link2_visual_1">
      <origin xyz="0.365 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.16"/></geometry>
      <material><color rgba="0.85 0.86 0.88 1"/></material>
    </visual>
    <collision name="link2_collision_1">
      <origin xyz="0.365 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.16"/></geometry>
    </collision>
  </link>

  <link name="link3">
    <inertial>
      <origin xyz="0.071665886772 0.065183278776 0" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.0164536" ixy="-0.00298769" ixz="0" iyy="0.00498384" iyz="0" izz="0.0171411"/>
    </inertial>
    <visual name="link3_visual_0">
      <origin xyz="0.045 0 0" rpy="0 0 0"/>
      <geometry><box size="0.09 0.11 0.12"/></geometry>
      <material><color rgba="0.85 0.86 0.88 1"/></material>
    </visual>
    <collision name="link3_collision_0">
      <origin xyz="0.045 0 0" rpy="0 0 0"/>
      <geometry><box size="0.09 0.11 0.12"/></geometry>
    </collision>
    <visual name="link3_visual_1">
      <origin xyz="0.09 0.11 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.22"/></geometry>
      <material><color rgba="0.95 0.55 0.15 1"/></material>
    </visual>
    <collision name="link3_collision_1">
      <origin xyz="0.09 0.11 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.22"/></geometry>
    </collision>
  </link>

  <link name="link4">
    <inertial>
      <origin xyz="0 0 -0.091328151754" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00451535" ixy="0" ixz="0" iyy="0.00429805" iyz="0" izz="0.00136138"/>
    </inertial>
    <visual name="link4_visual_0">
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.14"/></geometry>
      <material><color rgba="0.95 0.55 0.15 1"/></material>
    </visual>
    <collision name="link4_collision_0">
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.14"/></geometry>
    </collision>
    <visual name="link4_visual_1">
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><box size="0.07 0.11 0.05"/></geometry>
      <material><color rgba="0.85 0.86 0.88 1"/></material>
    </visual>
  </link>

  <link name="link5">
    <inertial>
      <origin xyz="0 0.01094292804 0" rpy="0 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.000715796" ixy="0" ixz="0" iyy="0.000571413" iyz="0" izz="0.000656507"/>
    </inertial>
    <visual name="link5_visual_0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.08"/></geometry>
      <material><color rgba="0.85 0.86 0.88 1"/></material>
    </visual>
    <collision name="link5_collision_0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.08"/></geometry>
    </collision>
    <visual name="link5_visual_1">
      <origin xyz="0 0.03 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.035" length="0.06"/></geometry>
      <material><color rgba="0.85 0.86 0.88 1"/></material>
    </visual>
  </link>

  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.012290993277" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000194029" ixy="0" ixz="0" iyy="0.000219106" iyz="0" izz="0.000156284"/>
    </inertial>
    <visual name="link6_visual_0">
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.02"/></geometry>
      <material><color rgba="0.25 0.27 0.30 1"/></material>
    </visual>
    <collision name="link6_collision_0">
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.02"/></geometry>
    </collision>
    <visual name="link6_visual_1">
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.06 0.045 0.05"/></geometry>
      <material><color rgba="0.08 0.08 0.08 1"/></material>
    </visual>
    <collision name="link6_collision_1">
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.06 0.045 0.05"/></geometry>
    </collision>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.335" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="5.7" effort="150.0"/>
  </joint>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.075 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.3161255787892263" upper="0.7853981633974483" velocity="5.2" effort="150.0"/>
  </joint>

  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.365 0 0" rpy="0 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5061454830783556" upper="4.468042885105484" velocity="6.5" effort="80.0"/>
  </joint>

  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.09 0.405 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.3161255787892263" upper="3.3161255787892263" velocity="6.5" effort="25.0"/>
  </joint>

  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="6.5" effort="25.0"/>
  </joint>

  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0.08 0" rpy="1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="10.5" effort="15.0"/>
  </joint>

  <transmission name="joint1_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint1">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="joint1_motor">
      <mechanicalReduction>1</mechanicalReduction>
      <drake:rotor_inertia value="5.0e-6"/>
      <drake:gear_ratio value="100.0"/>
    </actuator>
  </transmission>

  <transmission name="joint2_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint2">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="joint2_motor">
      <mechanicalReduction>1</mechanicalReduction>
      <drake:rotor_inertia value="5.0e-6"/>
      <drake:gear_ratio value="100.0"/>
    </actuator>
  </transmission>

  <transmission name="joint3_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint3">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="joint3_motor">
      <mechanicalReduction>1</mechanicalReduction>
      <drake:rotor_inertia value="5.0e-6"/>
      <drake:gear_ratio value="100.0"/>
    </actuator>
  </transmission>

  <transmission name="joint4_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint4">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="joint4_motor">
      <mechanicalReduction>1</mechanicalReduction>
      <drake:rotor_inertia value="5.0e-6"/>
      <drake:gear_ratio value="100.0"/>
    </actuator>
  </transmission>

  <transmission name="joint5_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint5">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="joint5_motor">
      <mechanicalReduction>1</mechanicalReduction>
      <drake:rotor_inertia value="5.0e-6"/>
      <drake:gear_ratio value="100.0"/>
    </actuator>
  </transmission>

  <transmission name="joint6_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint6">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="joint6_motor">
      <mechanicalReduction>1</mechanicalReduction>
      <drake:rotor_inertia value="5.0e-6"/>
      <drake:gear_ratio value="100.0"/>
    </actuator>
  </transmission>

  <!-- Camera mount: +Z out of the lens along z6, 0.05 m in front of the flange. -->
  <frame name="camera_optical" link="link6" xyz="0 0 0.05" rpy="0 0 0"/>

  <!-- The arm's links never collide with one another (visual servoing, not contact). -->
  <drake:collision_filter_group name="viper850_links">
    <drake:member link="base_link"/>
    <drake:member link="link1"/>
    <drake:member link="link2"/>
    <drake:member link="link3"/>
    <drake:member link="link4"/>
    <drake:member link="link5"/>
    <drake:member link="link6"/>
    <drake:ignored_collision_filter_group name="viper850_links"/>
  </drake:collision_filter_group>
</robot>
