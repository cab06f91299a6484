<?xml version="1.0"?>
<!-- Written by `python -m drake_biped.model_params`; edit the tables there, not here. -->
<!-- KennethChao/Amber3_FlatFeet basic_Amber_3.0_v02.nb, body_struct.yaml (set A of AMBER3.md). Total mass 28.181 kg. -->
<robot name="amber3" xmlns:drake="http://drake.mit.edu">
  <material name="torso"><color rgba="0.25 0.4 0.7 1"/></material>
  <material name="left"><color rgba="0.85 0.45 0.2 1"/></material>
  <material name="right"><color rgba="0.55 0.55 0.6 1"/></material>
  <material name="foot"><color rgba="0.2 0.2 0.2 1"/></material>
  <link name="torso">
    <!-- the torso frame is at the hip joint -->
    <!-- KennethChao/Amber3_FlatFeet body_struct.yaml: mass, COM 0.2511 m above the hip, tensor diagonal -->
    <inertial>
      <origin xyz="0 0 0.2511"/>
      <mass value="10.4188"/>
      <inertia ixx="0.188576" ixy="0" ixz="0" iyy="0.147543" iyz="0" izz="0.0594837"/>
    </inertial>
    <visual><origin xyz="0 0 0.275"/><geometry><box size="0.12 0.23 0.55"/></geometry><material name="torso"/></visual>
    <collision><origin xyz="0 0 0.325"/><geometry><box size="0.1 0.1 0.45"/></geometry></collision>
  </link>
  <!-- The floating base in the sagittal plane: coordinates (x, z, pitch); the axis is
       the plane normal, -y so that pitch turns like every other joint. -->
  <joint name="base" type="planar">
    <parent link="world"/><child link="torso"/><axis xyz="0 -1 0"/>
  </joint>
  <link name="left_thigh">
    <!-- KennethChao/Amber3_FlatFeet body_struct.yaml: COM 0.18672 m below the hip; tensor shared with shin -->
    <inertial>
      <origin xyz="0 0 -0.18672"/>
      <mass value="3.86506"/>
      <inertia ixx="0.0290324" ixy="0" ixz="0" iyy="0.0284252" iyz="0" izz="0.00319956"/>
    </inertial>
    <visual><origin xyz="0 0 -0.2032"/><geometry><box size="0.06 0.06 0.4064"/></geometry><material name="left"/></visual>
    <collision><origin xyz="0 0 -0.2032"/><geometry><box size="0.036 0.036 0.28448"/></geometry></collision>
  </link>
  <link name="left_shin">
    <!-- KennethChao/Amber3_FlatFeet body_struct.yaml: COM 0.21968 m above the ankle -->
    <inertial>
      <origin xyz="0 0 -0.18672"/>
      <mass value="3.86506"/>
      <inertia ixx="0.0290324" ixy="0" ixz="0" iyy="0.0284252" iyz="0" izz="0.00319956"/>
    </inertial>
    <visual><origin xyz="0 0 -0.2032"/><geometry><box size="0.05 0.05 0.4064"/></geometry><material name="left"/></visual>
    <collision><origin xyz="0 0 -0.2032"/><geometry><box size="0.03 0.03 0.28448"/></geometry></collision>
  </link>
  <link name="left_foot">
    <!-- KennethChao/Amber3_FlatFeet body_struct.yaml: mass, tensor; COM uncertain (about 0.038 m in front of the ankle, 0.0069 m above the sole) -->
    <inertial>
      <origin xyz="0.038 0 -0.0439"/>
      <mass value="1.151"/>
      <inertia ixx="0.00154104" ixy="0" ixz="0" iyy="0.00898267" iyz="0" izz="0.00849806"/>
    </inertial>
    <visual><origin xyz="0.0508 0 -0.0254"/><geometry><box size="0.2032 0.08 0.0508"/></geometry><material name="foot"/></visual>
    <!-- sole: toe 0.1524 m ahead of, heel 0.0508 m behind, ankle 0.0508 m above -->
    <collision name="heel">
      <origin xyz="-0.0508 0 -0.0458"/><geometry><sphere radius="0.005"/></geometry>
      <drake:proximity_properties>
        <drake:mu_static value="1"/>
        <drake:mu_dynamic value="1"/>
      </drake:proximity_properties>
    </collision>
    <collision name="toe">
      <origin xyz="0.1524 0 -0.0458"/><geometry><sphere radius="0.005"/></geometry>
      <drake:proximity_properties>
        <drake:mu_static value="1"/>
        <drake:mu_dynamic value="1"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <joint name="left_hip" type="revolute">
    <parent link="torso"/><child link="left_thigh"/>
    <origin xyz="0 0.09 0"/><axis xyz="0 -1 0"/>
    <limit lower="-1.6" upper="1.6" effort="71.5" velocity="20"/>
  </joint>
  <joint name="left_knee" type="revolute">
    <parent link="left_thigh"/><child link="left_shin"/>
    <origin xyz="0 0 -0.4064"/><axis xyz="0 -1 0"/>
    <limit lower="-2.4" upper="0" effort="71.5" velocity="20"/>
  </joint>
  <joint name="left_ankle" type="revolute">
    <parent link="left_shin"/><child link="left_foot"/>
    <origin xyz="0 0 -0.4064"/><axis xyz="0 -1 0"/>
    <limit lower="-1" upper="1" effort="71.5" velocity="20"/>
  </joint>
  <link name="right_thigh">
    <!-- KennethChao/Amber3_FlatFeet body_struct.yaml: COM 0.18672 m below the hip; tensor shared with shin -->
    <inertial>
      <origin xyz="0 0 -0.18672"/>
      <mass value="3.86506"/>
      <inertia ixx="0.0290324" ixy="0" ixz="0" iyy="0.0284252" iyz="0" izz="0.00319956"/>
    </inertial>
    <visual><origin xyz="0 0 -0.2032"/><geometry><box size="0.06 0.06 0.4064"/></geometry><material name="right"/></visual>
    <collision><origin xyz="0 0 -0.2032"/><geometry><box size="0.036 0.036 0.28448"/></geometry></collision>
  </link>
  <link name="right_shin">
    <!-- KennethChao/Amber3_FlatFeet body_struct.yaml: COM 0.21968 m above the ankle -->
    <inertial>
      <origin xyz="0 0 -0.18672"/>
      <mass value="3.86506"/>
      <inertia ixx="0.0290324" ixy="0" ixz="0" iyy="0.0284252" iyz="0" izz="0.00319956"/>
    </inertial>
    <visual><origin xyz="0 0 -0.2032"/><geometry><box size="0.05 0.05 0.4064"/></geometry><material name="right"/></visual>
    <collision><origin xyz="0 0 -0.2032"/><geometry><box size="0.03 0.03 0.28448"/></geometry></collision>
  </link>
  <link name="right_foot">
    <!-- KennethChao/Amber3_FlatFeet body_struct.yaml: mass, tensor; COM uncertain (about 0.038 m in front of the ankle, 0.0069 m above the sole) -->
    <inertial>
      <origin xyz="0.038 0 -0.0439"/>
      <mass value="1.151"/>
      <inertia ixx="0.00154104" ixy="0" ixz="0" iyy="0.00898267" iyz="0" izz="0.00849806"/>
    </inertial>
    <visual><origin xyz="0.0508 0 -0.0254"/><geometry><box size="0.2032 0.08 0.0508"/></geometry><material name="foot"/></visual>
    <!-- sole: toe 0.1524 m ahead of, heel 0.0508 m behind, ankle 0.0508 m above -->
    <collision name="heel">
      <origin xyz="-0.0508 0 -0.0458"/><geometry><sphere radius="0.005"/></geometry>
      <drake:proximity_properties>
        <drake:mu_static value="1"/>
        <drake:mu_dynamic value="1"/>
      </drake:proximity_properties>
    </collision>
    <collision name="toe">
      <origin xyz="0.1524 0 -0.0458"/><geometry><sphere radius="0.005"/></geometry>
      <drake:proximity_properties>
        <drake:mu_static value="1"/>
        <drake:mu_dynamic value="1"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <joint name="right_hip" type="revolute">
    <parent link="torso"/><child link="right_thigh"/>
    <origin xyz="0 -0.09 0"/><axis xyz="0 -1 0"/>
    <limit lower="-1.6" upper="1.6" effort="71.5" velocity="20"/>
  </joint>
  <joint name="right_knee" type="revolute">
    <parent link="right_thigh"/><child link="right_shin"/>
    <origin xyz="0 0 -0.4064"/><axis xyz="0 -1 0"/>
    <limit lower="-2.4" upper="0" effort="71.5" velocity="20"/>
  </joint>
  <joint name="right_ankle" type="revolute">
    <parent link="right_shin"/><child link="right_foot"/>
    <origin xyz="0 0 -0.4064"/><axis xyz="0 -1 0"/>
    <limit lower="-1" upper="1" effort="71.5" velocity="20"/>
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
  <frame name="left_sole" link="left_foot" xyz="0 0 -0.0508" rpy="0 0 0"/>
  <frame name="right_sole" link="right_foot" xyz="0 0 -0.0508" rpy="0 0 0"/>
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
