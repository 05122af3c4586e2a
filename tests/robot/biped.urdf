<?xml version="1.0"?>
<!-- A small biped for the robot tests: each leg is a continuous hip-yaw joint (so nq != nv),
     a hip-pitch and a knee joint; a head joint moves no foot; imu_frame is a rotated, offset
     sensor frame on the torso. Lengths: hip yaw at (0, +-0.1, -0.05), pitch 0.05 below it,
     thigh 0.4, shin 0.4. -->
<robot name="test_biped">
  <link name="torso">
    <inertial><origin xyz="0 0 0.1"/><mass value="5.0"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.03"/></inertial>
  </link>
  <joint name="imu_joint" type="fixed">
    <parent link="torso"/><child link="imu_frame"/>
    <origin xyz="0.05 -0.02 0.1" rpy="0 0 1.5707963267948966"/>
  </joint>
  <link name="imu_frame"/>
  <joint name="head_joint" type="revolute">
    <parent link="torso"/><child link="head"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-1.0" upper="1.0" effort="5" velocity="5"/>
  </joint>
  <link name="head">
    <inertial><origin xyz="0 0 0.05"/><mass value="1.0"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
  </link>

  <joint name="left_hip_yaw" type="continuous">
    <parent link="torso"/><child link="left_hip"/>
    <origin xyz="0 0.1 -0.05"/><axis xyz="0 0 1"/>
  </joint>
  <link name="left_hip">
    <inertial><origin xyz="0 0 -0.025"/><mass value="0.5"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005"/></inertial>
  </link>
  <joint name="left_hip_pitch" type="revolute">
    <parent link="left_hip"/><child link="left_thigh"/>
    <origin xyz="0 0 -0.05"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="50" velocity="10"/>
  </joint>
  <link name="left_thigh">
    <inertial><origin xyz="0 0 -0.2"/><mass value="1.0"/>
      <inertia ixx="0.0135" ixy="0" ixz="0" iyy="0.0135" iyz="0" izz="0.0005"/></inertial>
  </link>
  <joint name="left_knee" type="revolute">
    <parent link="left_thigh"/><child link="left_shin"/>
    <origin xyz="0 0 -0.4"/><axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.5" effort="50" velocity="10"/>
  </joint>
  <link name="left_shin">
    <inertial><origin xyz="0 0 -0.2"/><mass value="0.6"/>
      <inertia ixx="0.008" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.0003"/></inertial>
  </link>
  <joint name="left_foot_joint" type="fixed">
    <parent link="left_shin"/><child link="left_foot"/>
    <origin xyz="0 0 -0.4"/>
  </joint>
  <link name="left_foot">
    <inertial><origin xyz="0 0 0"/><mass value="0.1"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>

  <joint name="right_hip_yaw" type="continuous">
    <parent link="torso"/><child link="right_hip"/>
    <origin xyz="0 -0.1 -0.05"/><axis xyz="0 0 1"/>
  </joint>
  <link name="right_hip">
    <inertial><origin xyz="0 0 -0.025"/><mass value="0.5"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005"/></inertial>
  </link>
  <joint name="right_hip_pitch" type="revolute">
    <parent link="right_hip"/><child link="right_thigh"/>
    <origin xyz="0 0 -0.05"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="50" velocity="10"/>
  </joint>
  <link name="right_thigh">
    <inertial><origin xyz="0 0 -0.2"/><mass value="1.0"/>
      <inertia ixx="0.0135" ixy="0" ixz="0" iyy="0.0135" iyz="0" izz="0.0005"/></inertial>
  </link>
  <joint name="right_knee" type="revolute">
    <parent link="right_thigh"/><child link="right_shin"/>
    <origin xyz="0 0 -0.4"/><axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.5" effort="50" velocity="10"/>
  </joint>
  <link name="right_shin">
    <inertial><origin xyz="0 0 -0.2"/><mass value="0.6"/>
      <inertia ixx="0.008" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.0003"/></inertial>
  </link>
  <joint name="right_foot_joint" type="fixed">
    <parent link="right_shin"/><child link="right_foot"/>
    <origin xyz="0 0 -0.4"/>
  </joint>
  <link name="right_foot">
    <inertial><origin xyz="0 0 0"/><mass value="0.1"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
</robot>
