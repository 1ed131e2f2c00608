<?xml version="1.0"?>
<!-- A generic 24-node human skeleton for Kinecorr, written by the Kinecorr authors.
     Proportions are our own round numbers for a person of about 1.7 m; masses are rough.
     Frames: x forward, y left, z up; at zero configuration the person stands with arms down.
     Hips, spine, neck, head, collars, shoulders, ankles and wrists are ball joints; knees,
     elbows and toes bend about y; the hands are rigid end frames with mass. -->
<robot name="human24">
  <link name="pelvis">
    <inertial>
      <mass value="9.0"/>
      <inertia ixx="0.036" ixy="0" ixz="0" iyy="0.036" iyz="0" izz="0.036"/>
    </inertial>
  </link>
  <link name="left_thigh">
    <inertial>
      <mass value="7.0"/>
      <inertia ixx="0.028" ixy="0" ixz="0" iyy="0.028" iyz="0" izz="0.028"/>
    </inertial>
  </link>
  <link name="right_thigh">
    <inertial>
      <mass value="7.0"/>
      <inertia ixx="0.028" ixy="0" ixz="0" iyy="0.028" iyz="0" izz="0.028"/>
    </inertial>
  </link>
  <link name="spine1_link">
    <inertial>
      <mass value="4.0"/>
      <inertia ixx="0.016" ixy="0" ixz="0" iyy="0.016" iyz="0" izz="0.016"/>
    </inertial>
  </link>
  <link name="left_shank">
    <inertial>
      <mass value="3.2"/>
      <inertia ixx="0.0128" ixy="0" ixz="0" iyy="0.0128" iyz="0" izz="0.0128"/>
    </inertial>
  </link>
  <link name="right_shank">
    <inertial>
      <mass value="3.2"/>
      <inertia ixx="0.0128" ixy="0" ixz="0" iyy="0.0128" iyz="0" izz="0.0128"/>
    </inertial>
  </link>
  <link name="spine2_link">
    <inertial>
      <mass value="5.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <link name="left_foot_link">
    <inertial>
      <mass value="0.9"/>
      <inertia ixx="0.0036" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="0.0036"/>
    </inertial>
  </link>
  <link name="right_foot_link">
    <inertial>
      <mass value="0.9"/>
      <inertia ixx="0.0036" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="0.0036"/>
    </inertial>
  </link>
  <link name="spine3_link">
    <inertial>
      <mass value="8.0"/>
      <inertia ixx="0.032" ixy="0" ixz="0" iyy="0.032" iyz="0" izz="0.032"/>
    </inertial>
  </link>
  <link name="left_toes">
    <inertial>
      <mass value="0.2"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0008"/>
    </inertial>
  </link>
  <link name="right_toes">
    <inertial>
      <mass value="0.2"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0008"/>
    </inertial>
  </link>
  <link name="neck_link">
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <link name="left_collar_link">
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <link name="right_collar_link">
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <link name="head_link">
    <inertial>
      <mass value="4.5"/>
      <inertia ixx="0.018" ixy="0" ixz="0" iyy="0.018" iyz="0" izz="0.018"/>
    </inertial>
  </link>
  <link name="left_upper_arm">
    <inertial>
      <mass value="1.9"/>
      <inertia ixx="0.0076" ixy="0" ixz="0" iyy="0.0076" iyz="0" izz="0.0076"/>
    </inertial>
  </link>
  <link name="right_upper_arm">
    <inertial>
      <mass value="1.9"/>
      <inertia ixx="0.0076" ixy="0" ixz="0" iyy="0.0076" iyz="0" izz="0.0076"/>
    </inertial>
  </link>
  <link name="left_forearm">
    <inertial>
      <mass value="1.2"/>
      <inertia ixx="0.0048" ixy="0" ixz="0" iyy="0.0048" iyz="0" izz="0.0048"/>
    </inertial>
  </link>
  <link name="right_forearm">
    <inertial>
      <mass value="1.2"/>
      <inertia ixx="0.0048" ixy="0" ixz="0" iyy="0.0048" iyz="0" izz="0.0048"/>
    </inertial>
  </link>
  <link name="left_hand_link">
    <inertial>
      <mass value="0.3"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0012"/>
    </inertial>
  </link>
  <link name="right_hand_link">
    <inertial>
      <mass value="0.3"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0012"/>
    </inertial>
  </link>
  <link name="left_fingers">
    <inertial>
      <mass value="0.1"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <link name="right_fingers">
    <inertial>
      <mass value="0.1"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="left_hip" type="spherical">
    <origin xyz="0 0.09 -0.07" rpy="0 0 0"/>
    <parent link="pelvis"/>
    <child link="left_thigh"/>
  </joint>
  <joint name="right_hip" type="spherical">
    <origin xyz="0 -0.09 -0.07" rpy="0 0 0"/>
    <parent link="pelvis"/>
    <child link="right_thigh"/>
  </joint>
  <joint name="spine1" type="spherical">
    <origin xyz="-0.01 0 0.10" rpy="0 0 0"/>
    <parent link="pelvis"/>
    <child link="spine1_link"/>
  </joint>
  <joint name="left_knee" type="revolute">
    <origin xyz="0 0 -0.41" rpy="0 0 0"/>
    <parent link="left_thigh"/>
    <child link="left_shank"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.6" effort="200" velocity="20"/>
  </joint>
  <joint name="right_knee" type="revolute">
    <origin xyz="0 0 -0.41" rpy="0 0 0"/>
    <parent link="right_thigh"/>
    <child link="right_shank"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.6" effort="200" velocity="20"/>
  </joint>
  <joint name="spine2" type="spherical">
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <parent link="spine1_link"/>
    <child link="spine2_link"/>
  </joint>
  <joint name="left_ankle" type="spherical">
    <origin xyz="0 0 -0.40" rpy="0 0 0"/>
    <parent link="left_shank"/>
    <child link="left_foot_link"/>
  </joint>
  <joint name="right_ankle" type="spherical">
    <origin xyz="0 0 -0.40" rpy="0 0 0"/>
    <parent link="right_shank"/>
    <child link="right_foot_link"/>
  </joint>
  <joint name="spine3" type="spherical">
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <parent link="spine2_link"/>
    <child link="spine3_link"/>
  </joint>
  <joint name="left_foot" type="revolute">
    <origin xyz="0.13 0 -0.06" rpy="0 0 0"/>
    <parent link="left_foot_link"/>
    <child link="left_toes"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="200" velocity="20"/>
  </joint>
  <joint name="right_foot" type="revolute">
    <origin xyz="0.13 0 -0.06" rpy="0 0 0"/>
    <parent link="right_foot_link"/>
    <child link="right_toes"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="200" velocity="20"/>
  </joint>
  <joint name="neck" type="spherical">
    <origin xyz="0 0 0.21" rpy="0 0 0"/>
    <parent link="spine3_link"/>
    <child link="neck_link"/>
  </joint>
  <joint name="left_collar" type="spherical">
    <origin xyz="0 0.07 0.14" rpy="0 0 0"/>
    <parent link="spine3_link"/>
    <child link="left_collar_link"/>
  </joint>
  <joint name="right_collar" type="spherical">
    <origin xyz="0 -0.07 0.14" rpy="0 0 0"/>
    <parent link="spine3_link"/>
    <child link="right_collar_link"/>
  </joint>
  <joint name="head" type="spherical">
    <origin xyz="0.02 0 0.10" rpy="0 0 0"/>
    <parent link="neck_link"/>
    <child link="head_link"/>
  </joint>
  <joint name="left_shoulder" type="spherical">
    <origin xyz="0 0.12 -0.01" rpy="0 0 0"/>
    <parent link="left_collar_link"/>
    <child link="left_upper_arm"/>
  </joint>
  <joint name="right_shoulder" type="spherical">
    <origin xyz="0 -0.12 -0.01" rpy="0 0 0"/>
    <parent link="right_collar_link"/>
    <child link="right_upper_arm"/>
  </joint>
  <joint name="left_elbow" type="revolute">
    <origin xyz="0 0 -0.27" rpy="0 0 0"/>
    <parent link="left_upper_arm"/>
    <child link="left_forearm"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="0.0" effort="200" velocity="20"/>
  </joint>
  <joint name="right_elbow" type="revolute">
    <origin xyz="0 0 -0.27" rpy="0 0 0"/>
    <parent link="right_upper_arm"/>
    <child link="right_forearm"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="0.0" effort="200" velocity="20"/>
  </joint>
  <joint name="left_wrist" type="spherical">
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <parent link="left_forearm"/>
    <child link="left_hand_link"/>
  </joint>
  <joint name="right_wrist" type="spherical">
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <parent link="right_forearm"/>
    <child link="right_hand_link"/>
  </joint>
  <joint name="left_hand" type="fixed">
    <origin xyz="0 0 -0.08" rpy="0 0 0"/>
    <parent link="left_hand_link"/>
    <child link="left_fingers"/>
  </joint>
  <joint name="right_hand" type="fixed">
    <origin xyz="0 0 -0.08" rpy="0 0 0"/>
    <parent link="right_hand_link"/>
    <child link="right_fingers"/>
  </joint>
</robot>
