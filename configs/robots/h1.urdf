<?xml version="1.0"?>
<!-- Unitree H1 for Kinecorr, written by the Kinecorr authors from published figures
     (joint origins, axes, limits, masses, inertias of the 2025 unitree_ros revision). Collision geometry is
     primitive shapes only; there are no meshes. Frames: x forward, y left, z up. -->
<robot name="h1">
  <link name="pelvis">
    <inertial>
      <origin xyz="-0.0004 3.7e-05 -0.046864" rpy="0 0 0"/>
      <mass value="5.983"/>
      <inertia ixx="0.049168411" ixy="-1.9869e-05" ixz="-4.846e-05" iyy="0.009025844" iyz="3.431e-06" izz="0.053155891"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
    </collision>
  </link>
  <link name="left_hip_yaw_link">
    <inertial>
      <origin xyz="-0.061433 0.000017 0.007627" rpy="0 0 0"/>
      <mass value="2.965"/>
      <inertia ixx="0.005321009" ixy="2.253e-06" ixz="-0.000876895" iyy="0.005017692" iyz="1.134e-06" izz="0.004100851"/>
    </inertial>
    <collision>
      <origin xyz="0.02 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.01" length="0.02"/>
      </geometry>
    </collision>
  </link>
  <link name="left_hip_roll_link">
    <inertial>
      <origin xyz="-0.005276 -0.013573 4e-06" rpy="0 0 0"/>
      <mass value="2.715"/>
      <inertia ixx="0.003080049" ixy="0.00016894" ixz="-2.442e-06" iyy="0.004367226" iyz="4.32e-07" izz="0.003475582"/>
    </inertial>
    <collision>
      <origin xyz="0 0.06 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.02" length="0.01"/>
      </geometry>
    </collision>
  </link>
  <link name="left_hip_pitch_link">
    <inertial>
      <origin xyz="0.007636 -0.029298 -0.08267" rpy="0 0 0"/>
      <mass value="4.953"/>
      <inertia ixx="0.096268791" ixy="-0.000853307" ixz="0.00452083" iyy="0.095311563" iyz="0.010678487" izz="0.008309394"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.2"/>
      </geometry>
    </collision>
  </link>
  <link name="left_knee_link">
    <inertial>
      <origin xyz="0.003406 -0.005279 -0.143702" rpy="0 0 0"/>
      <mass value="2.824"/>
      <inertia ixx="0.023792186" ixy="-0.000201965" ixz="0.001348223" iyy="0.024505066" iyz="0.00034273" izz="0.003235744"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.2"/>
      </geometry>
    </collision>
  </link>
  <link name="left_ankle_link">
    <inertial>
      <origin xyz="0.042537 0 -0.041674" rpy="0 0 0"/>
      <mass value="0.725"/>
      <inertia ixx="0.000236702" ixy="0" ixz="0.000197223" iyy="0.003296133" iyz="0" izz="0.003145554"/>
    </inertial>
    <collision>
      <origin xyz="0.05 0 -0.05" rpy="0 0 0"/>
      <geometry>
        <box size="0.28 0.03 0.024"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hip_yaw_link">
    <inertial>
      <origin xyz="-0.061433 -1.7e-05 0.007627" rpy="0 0 0"/>
      <mass value="2.965"/>
      <inertia ixx="0.005321009" ixy="-2.253e-06" ixz="-0.000876895" iyy="0.005017692" iyz="-1.134e-06" izz="0.004100851"/>
    </inertial>
    <collision>
      <origin xyz="0.02 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.01" length="0.02"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hip_roll_link">
    <inertial>
      <origin xyz="-0.005276 0.013573 4e-06" rpy="0 0 0"/>
      <mass value="2.715"/>
      <inertia ixx="0.003080049" ixy="-0.00016894" ixz="-2.442e-06" iyy="0.004367226" iyz="-4.32e-07" izz="0.003475582"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.06 0" rpy="-1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.02" length="0.01"/>
      </geometry>
    </collision>
  </link>
  <link name="right_hip_pitch_link">
    <inertial>
      <origin xyz="0.007636 0.029298 -0.08267" rpy="0 0 0"/>
      <mass value="4.953"/>
      <inertia ixx="0.096268791" ixy="0.000853307" ixz="0.00452083" iyy="0.095311563" iyz="-0.010678487" izz="0.008309394"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.2"/>
      </geometry>
    </collision>
  </link>
  <link name="right_knee_link">
    <inertial>
      <origin xyz="0.003406 0.005279 -0.143702" rpy="0 0 0"/>
      <mass value="2.824"/>
      <inertia ixx="0.023792186" ixy="0.000201965" ixz="0.001348223" iyy="0.024505066" iyz="-0.00034273" izz="0.003235744"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.2"/>
      </geometry>
    </collision>
  </link>
  <link name="right_ankle_link">
    <inertial>
      <origin xyz="0.042537 0 -0.041674" rpy="0 0 0"/>
      <mass value="0.725"/>
      <inertia ixx="0.000236702" ixy="0" ixz="0.000197223" iyy="0.003296133" iyz="0" izz="0.003145554"/>
    </inertial>
    <collision>
      <origin xyz="0.05 0 -0.05" rpy="0 0 0"/>
      <geometry>
        <box size="0.28 0.03 0.024"/>
      </geometry>
    </collision>
  </link>
  <link name="torso_link">
    <inertial>
      <origin xyz="0.000489 0.002797 0.20484" rpy="0 0 0"/>
      <mass value="17.789"/>
      <inertia ixx="0.4873" ixy="-0.00053763" ixz="0.0020276" iyy="0.40963" iyz="-0.00074582" izz="0.12785"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry>
        <box size="0.08 0.16 0.1"/>
      </geometry>
    </collision>
  </link>
  <link name="left_shoulder_pitch_link">
    <inertial>
      <origin xyz="0.005045 0.053657 -0.015715" rpy="0 0 0"/>
      <mass value="1.142"/>
      <inertia ixx="0.0012985" ixy="-1.7333e-05" ixz="8.683e-06" iyy="0.00087279" iyz="3.9656e-05" izz="0.00097338"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.05 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.04"/>
      </geometry>
    </collision>
  </link>
  <link name="left_shoulder_roll_link">
    <inertial>
      <origin xyz="0.000679 0.00115 -0.094076" rpy="0 0 0"/>
      <mass value="0.852"/>
      <inertia ixx="0.0015742" ixy="2.298e-06" ixz="-7.2265e-05" iyy="0.0016973" iyz="-6.3691e-05" izz="0.0010183"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.01"/>
      </geometry>
    </collision>
  </link>
  <link name="left_shoulder_yaw_link">
    <inertial>
      <origin xyz="0.01365 0.002767 -0.16266" rpy="0 0 0"/>
      <mass value="0.862"/>
      <inertia ixx="0.003664" ixy="-1.0671e-05" ixz="0.00034733" iyy="0.0040789" iyz="7.0213e-05" izz="0.00066383"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.11" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.01"/>
      </geometry>
    </collision>
  </link>
  <link name="left_elbow_link">
    <inertial>
      <origin xyz="0.164862 0.000118 -0.015734" rpy="0 0 0"/>
      <mass value="0.745"/>
      <inertia ixx="0.00042388" ixy="-3.6086e-05" ixz="0.00029293" iyy="0.0060062" iyz="4.664e-06" izz="0.0060023"/>
    </inertial>
    <collision>
      <origin xyz="0.125 0 0" rpy="0 1.57 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.09"/>
      </geometry>
    </collision>
  </link>
  <link name="right_shoulder_pitch_link">
    <inertial>
      <origin xyz="0.005045 -0.053657 -0.015715" rpy="0 0 0"/>
      <mass value="1.142"/>
      <inertia ixx="0.0012985" ixy="1.7333e-05" ixz="8.683e-06" iyy="0.00087279" iyz="-3.9656e-05" izz="0.00097338"/>
    </inertial>
    <collision>
      <origin xyz="0 0.05 0" rpy="-1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.04"/>
      </geometry>
    </collision>
  </link>
  <link name="right_shoulder_roll_link">
    <inertial>
      <origin xyz="0.000679 -0.00115 -0.094076" rpy="0 0 0"/>
      <mass value="0.852"/>
      <inertia ixx="0.0015742" ixy="-2.298e-06" ixz="-7.2265e-05" iyy="0.0016973" iyz="6.3691e-05" izz="0.0010183"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.01"/>
      </geometry>
    </collision>
  </link>
  <link name="right_shoulder_yaw_link">
    <inertial>
      <origin xyz="0.01365 -0.002767 -0.16266" rpy="0 0 0"/>
      <mass value="0.862"/>
      <inertia ixx="0.003664" ixy="1.0671e-05" ixz="0.00034733" iyy="0.0040789" iyz="-7.0213e-05" izz="0.00066383"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.11" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.01"/>
      </geometry>
    </collision>
  </link>
  <link name="right_elbow_link">
    <inertial>
      <origin xyz="0.164862 -0.000118 -0.015734" rpy="0 0 0"/>
      <mass value="0.745"/>
      <inertia ixx="0.00042388" ixy="3.6086e-05" ixz="0.00029293" iyy="0.0060062" iyz="-4.664e-06" izz="0.0060023"/>
    </inertial>
    <collision>
      <origin xyz="0.125 0 0" rpy="0 1.57 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.09"/>
      </geometry>
    </collision>
  </link>
  <!-- Massless sensor frame: folded away by the default fixed-joint rule. -->
  <link name="imu_link"/>
  <joint name="left_hip_yaw_joint" type="revolute">
    <origin xyz="0 0.0875 -0.1742" rpy="0 0 0"/>
    <parent link="pelvis"/>
    <child link="left_hip_yaw_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.43" upper="0.43" effort="200" velocity="23"/>
  </joint>
  <joint name="left_hip_roll_joint" type="revolute">
    <origin xyz="0.039468 0 0" rpy="0 0 0"/>
    <parent link="left_hip_yaw_link"/>
    <child link="left_hip_roll_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.43" upper="0.43" effort="200" velocity="23"/>
  </joint>
  <joint name="left_hip_pitch_joint" type="revolute">
    <origin xyz="0 0.11536 0" rpy="0 0 0"/>
    <parent link="left_hip_roll_link"/>
    <child link="left_hip_pitch_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14" upper="2.53" effort="200" velocity="23"/>
  </joint>
  <joint name="left_knee_joint" type="revolute">
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <parent link="left_hip_pitch_link"/>
    <child link="left_knee_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.26" upper="2.05" effort="300" velocity="14"/>
  </joint>
  <joint name="left_ankle_joint" type="revolute">
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <parent link="left_knee_link"/>
    <child link="left_ankle_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.87" upper="0.52" effort="40" velocity="9"/>
  </joint>
  <joint name="right_hip_yaw_joint" type="revolute">
    <origin xyz="0 -0.0875 -0.1742" rpy="0 0 0"/>
    <parent link="pelvis"/>
    <child link="right_hip_yaw_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.43" upper="0.43" effort="200" velocity="23"/>
  </joint>
  <joint name="right_hip_roll_joint" type="revolute">
    <origin xyz="0.039468 0 0" rpy="0 0 0"/>
    <parent link="right_hip_yaw_link"/>
    <child link="right_hip_roll_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.43" upper="0.43" effort="200" velocity="23"/>
  </joint>
  <joint name="right_hip_pitch_joint" type="revolute">
    <origin xyz="0 -0.11536 0" rpy="0 0 0"/>
    <parent link="right_hip_roll_link"/>
    <child link="right_hip_pitch_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14" upper="2.53" effort="200" velocity="23"/>
  </joint>
  <joint name="right_knee_joint" type="revolute">
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <parent link="right_hip_pitch_link"/>
    <child link="right_knee_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.26" upper="2.05" effort="300" velocity="14"/>
  </joint>
  <joint name="right_ankle_joint" type="revolute">
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <parent link="right_knee_link"/>
    <child link="right_ankle_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.87" upper="0.52" effort="40" velocity="9"/>
  </joint>
  <joint name="torso_joint" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="pelvis"/>
    <child link="torso_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.35" upper="2.35" effort="200" velocity="23"/>
  </joint>
  <joint name="left_shoulder_pitch_joint" type="revolute">
    <origin xyz="0.0055 0.15535 0.42999" rpy="0.43633 0 0"/>
    <parent link="torso_link"/>
    <child link="left_shoulder_pitch_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.87" upper="2.87" effort="40" velocity="9"/>
  </joint>
  <joint name="left_shoulder_roll_joint" type="revolute">
    <origin xyz="-0.0055 0.0565 -0.0165" rpy="-0.43633 0 0"/>
    <parent link="left_shoulder_pitch_link"/>
    <child link="left_shoulder_roll_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.34" upper="3.11" effort="40" velocity="9"/>
  </joint>
  <joint name="left_shoulder_yaw_joint" type="revolute">
    <origin xyz="0 0 -0.1343" rpy="0 0 0"/>
    <parent link="left_shoulder_roll_link"/>
    <child link="left_shoulder_yaw_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.3" upper="4.45" effort="18" velocity="20"/>
  </joint>
  <joint name="left_elbow_joint" type="revolute">
    <origin xyz="0.0185 0 -0.198" rpy="0 0 0"/>
    <parent link="left_shoulder_yaw_link"/>
    <child link="left_elbow_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.25" upper="2.61" effort="18" velocity="20"/>
  </joint>
  <joint name="right_shoulder_pitch_joint" type="revolute">
    <origin xyz="0.0055 -0.15535 0.42999" rpy="-0.43633 0 0"/>
    <parent link="torso_link"/>
    <child link="right_shoulder_pitch_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.87" upper="2.87" effort="40" velocity="9"/>
  </joint>
  <joint name="right_shoulder_roll_joint" type="revolute">
    <origin xyz="-0.0055 -0.0565 -0.0165" rpy="0.43633 0 0"/>
    <parent link="right_shoulder_pitch_link"/>
    <child link="right_shoulder_roll_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.11" upper="0.34" effort="40" velocity="9"/>
  </joint>
  <joint name="right_shoulder_yaw_joint" type="revolute">
    <origin xyz="0 0 -0.1343" rpy="0 0 0"/>
    <parent link="right_shoulder_roll_link"/>
    <child link="right_shoulder_yaw_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.45" upper="1.3" effort="18" velocity="20"/>
  </joint>
  <joint name="right_elbow_joint" type="revolute">
    <origin xyz="0.0185 0 -0.198" rpy="0 0 0"/>
    <parent link="right_shoulder_yaw_link"/>
    <child link="right_elbow_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.25" upper="2.61" effort="18" velocity="20"/>
  </joint>
  <joint name="imu_joint" type="fixed">
    <origin xyz="-0.04452 -0.01891 0.27756" rpy="0 0 0"/>
    <parent link="torso_link"/>
    <child link="imu_link"/>
  </joint>
</robot>
