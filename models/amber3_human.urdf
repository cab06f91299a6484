<?xml version="1.0"?>
<!-- Written by `python -m drake_biped.model_params`; edit the tables there, not here. -->
<!-- KennethChao/Amber3_FlatFeet basic_spring_Case8_1.nb (set B of AMBER3.md); torque limit not in the source: 300 N m chosen for a 80 kg human-scale model. Total mass 79.776 kg. -->
<robot name="amber3_human" xmlns:drake="http://drake.mit.edu">
  <material name="torso"><color rgba="0.25 0.4 0.7 1"/></material>
  <material name="left"><color rgba="0.85 0.45 0.2 1"/></material>
  <material name="right"><color rgba="0.55 0.55 0.6 1"/></material>
  <material name="foot"><color rgba="0.2 0.2 0.2 1"/></material>
  <link name="torso">
    <!-- the torso frame is at the hip joint -->
    <!-- KennethChao/Amber3_FlatFeet basic_spring_Case8_1.nb: mass, COM 0.24 m above the hip, I_yy -->
    <inertial>
      <origin xyz="0 0 0.24"/>
      <mass value="51.38"/>
      <inertia ixx="0.41198" ixy="0" ixz="0" iyy="0.41198" iyz="0" izz="0.123594"/>
    </inertial>
    <visual><origin xyz="0 0 0.31"/><geometry><box size="0.12 0.27 0.62"/></geometry><material name="torso"/></visual>
    <collision><origin xyz="0 0 0.36"/><geometry><box size="0.1 0.1 0.52"/></geometry></collision>
  </link>
  <!-- The floating base in the sagittal plane: coordinates (x, z, pitch); the axis is
       the plane normal, -y so that pitch turns like every other joint. -->
  <joint name="base" type="planar">
    <parent link="world"/><child link="torso"/><axis xyz="0 -1 0"/>
  </joint>
  <link name="left_thigh">
    <!-- KennethChao/Amber3_FlatFeet basic_spring_Case8_1.nb: mass, COM (-0.0063, 0.26826 above the knee) -->
    <inertial>
      <origin xyz="-0.0063 0 -0.15174"/>
      <mass value="8.90135"/>
      <inertia ixx="0.267" ixy="0" ixz="0" iyy="0.267" iyz="0" izz="0.0801"/>
    </inertial>
    <visual><origin xyz="0 0 -0.21"/><geometry><box size="0.06 0.06 0.42"/></geometry><material name="left"/></visual>
    <collision><origin xyz="0 0 -0.21"/><geometry><box size="0.036 0.036 0.294"/></geometry></collision>
  </link>
  <link name="left_shin">
    <!-- KennethChao/Amber3_FlatFeet basic_spring_Case8_1.nb: mass, COM (0.00145, 0.23752 above the ankle) -->
    <inertial>
      <origin xyz="0.00145 0 -0.18248"/>
      <mass value="4.22757"/>
      <inertia ixx="0.04662" ixy="0" ixz="0" iyy="0.04662" iyz="0" izz="0.013986"/>
    </inertial>
    <visual><origin xyz="0 0 -0.21"/><geometry><box size="0.05 0.05 0.42"/></geometry><material name="left"/></visual>
    <collision><origin xyz="0 0 -0.21"/><geometry><box size="0.03 0.03 0.294"/></geometry></collision>
  </link>
  <link name="left_foot">
    <!-- KennethChao/Amber3_FlatFeet basic_spring_Case8_1.nb: mass, COM (0.02953, 0.01076 above the sole) -->
    <inertial>
      <origin xyz="0.02953 0 -0.03924"/>
      <mass value="1.06914"/>
      <inertia ixx="0.007644" ixy="0" ixz="0" iyy="0.007644" iyz="0" izz="0.007644"/>
    </inertial>
    <visual><origin xyz="0.05 0 -0.025"/><geometry><box size="0.3 0.08 0.05"/></geometry><material name="foot"/></visual>
    <!-- sole: toe 0.2 m ahead of, heel 0.1 m behind, ankle 0.05 m above -->
    <collision name="heel">
      <origin xyz="-0.1 0 -0.045"/><geometry><sphere radius="0.005"/></geometry>
      <drake:proximity_properties>
        <drake:mu_static value="1"/>
        <drake:mu_dynamic value="1"/>
      </drake:proximity_properties>
    </collision>
    <collision name="toe">
      <origin xyz="0.2 0 -0.045"/><geometry><sphere radius="0.005"/></geometry>
      <drake:proximity_properties>
        <drake:mu_static value="1"/>
        <drake:mu_dynamic value="1"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <joint name="left_hip" type="revolute">
    <parent link="torso"/><child link="left_thigh"/>
    <origin xyz="0 0.11 0"/><axis xyz="0 -1 0"/>
    <limit lower="-1.6" upper="1.6" effort="300" velocity="20"/>
  </joint>
  <joint name="left_knee" type="revolute">
    <parent link="left_thigh"/><child link="left_shin"/>
    <origin xyz="0 0 -0.42"/><axis xyz="0 -1 0"/>
    <limit lower="-2.4" upper="0" effort="300" velocity="20"/>
  </joint>
  <joint name="left_ankle" type="revolute">
    <parent link="left_shin"/><child link="left_foot"/>
    <origin xyz="0 0 -0.42"/><axis xyz="0 -1 0"/>
    <limit lower="-1" upper="1" effort="300" velocity="20"/>
  </joint>
  <link name="right_thigh">
    <!-- KennethChao/Amber3_FlatFeet basic_spring_Case8_1.nb: mass, COM (-0.0063, 0.26826 above the knee) -->
    <inertial>
      <origin xyz="-0.0063 0 -0.15174"/>
      <mass value="8.90135"/>
      <inertia ixx="0.267" ixy="0" ixz="0" iyy="0.267" iyz="0" izz="0.0801"/>
    </inertial>
    <visual><origin xyz="0 0 -0.21"/><geometry><box size="0.06 0.06 0.42"/></geometry><material name="right"/></visual>
    <collision><origin xyz="0 0 -0.21"/><geometry><box size="0.036 0.036 0.294"/></geometry></collision>
  </link>
  <link name="right_shin">
    <!-- KennethChao/Amber3_FlatFeet basic_spring_Case8_1.nb: mass, COM (0.00145, 0.23752 above the ankle) -->
    <inertial>
      <origin xyz="0.00145 0 -0.18248"/>
      <mass value="4.22757"/>
      <inertia ixx="0.04662" ixy="0" ixz="0" iyy="0.04662" iyz="0" izz="0.013986"/>
    </inertial>
    <visual><origin xyz="0 0 -0.21"/><geometry><box size="0.05 0.05 0.42"/></geometry><material name="right"/></visual>
    <collision><origin xyz="0 0 -0.21"/><geometry><box size="0.03 0.03 0.294"/></geometry></collision>
  </link>
  <link name="right_foot">
    <!-- KennethChao/Amber3_FlatFeet basic_spring_Case8_1.nb: mass, COM (0.02953, 0.01076 above the sole) -->
    <inertial>
      <origin xyz="0.02953 0 -0.03924"/>
      <mass value="1.06914"/>
      <inertia ixx="0.007644" ixy="0" ixz="0" iyy="0.007644" iyz="0" izz="0.007644"/>
    </inertial>
    <visual><origin xyz="0.05 0 -0.025"/><geometry><box size="0.3 0.08 0.05"/></geometry><material name="foot"/></visual>
    <!-- sole: toe 0.2 m ahead of, heel 0.1 m behind, ankle 0.05 m above -->
    <collision name="heel">
      <origin xyz="-0.1 0 -0.045"/><geometry><sphere radius="0.005"/></geometry>
      <drake:proximity_properties>
        <drake:mu_static value="1"/>
        <drake:mu_dynamic value="1"/>
      </drake:proximity_properties>
    </collision>
    <collision name="toe">
      <origin xyz="0.2 0 -0.045"/><geometry><sphere radius="0.005"/></geometry>
      <drake:proximity_properties>
        <drake:mu_static value="1"/>
        <drake:mu_dynamic value="1"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <joint name="right_hip" type="revolute">
    <parent link="torso"/><child link="right_thigh"/>
    <origin xyz="0 -0.11 0"/><axis xyz="0 -1 0"/>
    <limit lower="-1.6" upper="1.6" effort="300" velocity="20"/>
  </joint>
  <joint name="right_knee" type="revolute">
    <parent link="right_thigh"/><child link="right_shin"/>
    <origin xyz="0 0 -0.42"/><axis xyz="0 -1 0"/>
    <limit lower="-2.4" upper="0" effort="300" velocity="20"/>
  </joint>
  <joint name="right_ankle" type="revolute">
    <parent link="right_shin"/><child link="right_foot"/>
    <origin xyz="0 0 -0.42"/><axis xyz="0 -1 0"/>
    <limit lower="-1" upper="1" effort="300" velocity="20"/>
  </joint>
  <transmission name="left_hip_transmission" type="SimpleTransmission">
    <joint name="left_hip"/>
    <actuator name="left_hip_motor"/>
  </transmission>
  <transmission name="left_knee_transmission" type="SimpleTransmission">
    <joint name="left_knee"/>
    <actuator name="left_knee_motor"/>
  </transmission>
  <transmission name="left_ankle_transmission" type="SimpleTransmission">
    <joint name="left_ankle"/>
    <actuator name="left_ankle_motor"/>
  </transmission>
  <transmission name="right_hip_transmission" type="SimpleTransmission">
    <joint name="right_hip"/>
    <actuator name="right_hip_motor"/>
  </transmission>
  <transmission name="right_knee_transmission" type="SimpleTransmission">
    <joint name="right_knee"/>
    <actuator name="right_knee_motor"/>
  </transmission>
  <transmission name="right_ankle_transmission" type="SimpleTransmission">
    <joint name="right_ankle"/>
    <actuator name="right_ankle_motor"/>
  </transmission>
  <frame name="left_sole" link="left_foot" xyz="0 0 -0.05" rpy="0 0 0"/>
  <frame name="right_sole" link="right_foot" xyz="0 0 -0.05" rpy="0 0 0"/>
  <drake:collision_filter_group name="robot">
    <drake:member link="torso"/>
    <drake:member link="left_thigh"/>
    <drake:member link="left_shin"/>
    <drake:member link="left_foot"/>
    <drake:member link="right_thigh"/>
    <drake:member link="right_shin"/>
    <drake:member link="right_foot"/>
    <drake:ignored_collision_filter_group name="robot"/>
  </drake:collision_filter_group>
</robot>
