<?xml version="1.0"?>
<!-- Universal Robots UR10e for Kinecorr, written by the Kinecorr authors from published figures: joint origins,
     axes, limits and link masses of Universal Robots' ROS 2 description 2.4.5 (the same numbers as UR's
     published DH table: d1 0.1807, a2 -0.6127, a3 -0.57155, d4 0.17415, d5 0.11985, d6 0.11655) and its
     shoulder and elbow offsets (0.1762, 0.0393: where the upper-arm and forearm tubes sit along the joint axes).
     Simplified: no world link or base_joint (base_link is the root); collision and visual geometry are our own
     primitive cylinders (radius 0.075 base, shoulder and upper arm, 0.06 forearm, 0.05 wrists), no meshes; each
     inertial is a rough estimate of our own, the centre of mass at the volume centroid of the link's shapes and
     a diagonal inertia of a solid cylinder of the link's mass sized like its main shape.
     base_link, base, ft_frame and flange are massless frames; tool0 carries a nominal 0.05 kg (see there).
     Frames: base_link on the mounting surface, z up; at zero configuration the arm is stretched along
     base_link's +x. -->
<robot name="ur10e">
  <!-- Mounting frame (the ROS description's base_link): massless, no shape. -->
  <link name="base_link"/>
  <!-- Base, turned by pi about z like the ROS description's. -->
  <link name="base_link_inertia">
    <inertial>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.008325" ixy="0" ixz="0" iyy="0.008325" iyz="0" izz="0.01125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.075" length="0.09"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.075" length="0.09"/>
      </geometry>
    </collision>
  </link>
  <!-- Shoulder-pan housing down to the base, and the shoulder-lift housing along -y (the lift axis). -->
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 -0.0204167 -0.00458333" rpy="0 0 0"/>
      <mass value="7.369"/>
      <inertia ixx="0.0270811" ixy="0" ixz="0" iyy="0.0270811" iyz="0" izz="0.0207253"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0075" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.075" length="0.165"/>
      </geometry>
    </visual>
    <visual>
      <origin xyz="0 -0.0525 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.075" length="0.105"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.0075" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.075" length="0.165"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.0525 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.075" length="0.105"/>
      </geometry>
    </collision>
  </link>
  <!-- Upper-arm tube from the shoulder-lift axis to the elbow axis (x = -0.6127), 0.1762 along the axes, and
       the elbow housing on the elbow axis down to the forearm. -->
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.344057 0 0.170883" rpy="0 0 0"/>
      <mass value="13.051"/>
      <inertia ixx="0.0367059" ixy="0" ixz="0" iyy="0.426633" iyz="0" izz="0.426633"/>
    </inertial>
    <visual>
      <origin xyz="-0.30635 0 0.1762" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.075" length="0.6127"/>
      </geometry>
    </visual>
    <visual>
      <origin xyz="-0.6127 0 0.133" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.075" length="0.086"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="-0.30635 0 0.1762" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.075" length="0.6127"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="-0.6127 0 0.133" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.075" length="0.086"/>
      </geometry>
    </collision>
  </link>
  <!-- Forearm tube from the elbow axis to the wrist-1 axis (x = -0.57155), 0.0393 along the axes, and the
       wrist-1 housing on that axis up to the wrist-1 link (z = 0.17415). -->
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.324238 0 0.042086" rpy="0 0 0"/>
      <mass value="3.989"/>
      <inertia ixx="0.0071802" ixy="0" ixz="0" iyy="0.11218" iyz="0" izz="0.11218"/>
    </inertial>
    <visual>
      <origin xyz="-0.285775 0 0.0393" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.57155"/>
      </geometry>
    </visual>
    <visual>
      <origin xyz="-0.57155 0 0.06" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.128"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="-0.285775 0 0.0393" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.57155"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="-0.57155 0 0.06" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.128"/>
      </geometry>
    </collision>
  </link>
  <!-- Wrist-2 housing along -y, towards wrist_2_joint at y = -0.11985. -->
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 -0.01 0" rpy="0 0 0"/>
      <mass value="2.1"/>
      <inertia ixx="0.0038325" ixy="0" ixz="0" iyy="0.002625" iyz="0" izz="0.0038325"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.01 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.12"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 -0.01 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.12"/>
      </geometry>
    </collision>
  </link>
  <!-- Wrist-3 housing along +y, up to the wrist-3 cap. -->
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0.01333 0" rpy="0 0 0"/>
      <mass value="1.98"/>
      <inertia ixx="0.00348346" ixy="0" ixz="0" iyy="0.002475" iyz="0" izz="0.00348346"/>
    </inertial>
    <visual>
      <origin xyz="0 0.01333 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.11667"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0.01333 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.11667"/>
      </geometry>
    </collision>
  </link>
  <!-- Wrist-3 cap behind the flange face (the origin), along -z. -->
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 -0.0225" rpy="0 0 0"/>
      <mass value="0.615"/>
      <inertia ixx="0.000415125" ixy="0" ixz="0" iyy="0.000415125" iyz="0" izz="0.000622687"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0225" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.045"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.0225" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.045"/>
      </geometry>
    </collision>
  </link>
  <!-- Force-torque sensor frame: massless, no shape. -->
  <link name="ft_frame"/>
  <!-- The ROS-Industrial base frame (base_link turned by pi): massless, no shape. -->
  <link name="base"/>
  <!-- Flange frame: massless, no shape. -->
  <link name="flange"/>
  <!-- Tool frame carrying a nominal 0.05 kg tool-flange plate of our own (63 mm across, 6 mm thick, on the
       flange face), so that it is no massless leaf (heavier than the graph's default min_leaf_mass, 0.01 kg). -->
  <link name="tool0">
    <inertial>
      <origin xyz="0 0 0.003" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1.25531e-05" ixy="0" ixz="0" iyy="1.25531e-05" iyz="0" izz="2.48063e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.003" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0315" length="0.006"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.003" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.0315" length="0.006"/>
      </geometry>
    </collision>
  </link>
  <joint name="base_link-base_link_inertia" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
    <parent link="base_link"/>
    <child link="base_link_inertia"/>
  </joint>
  <joint name="shoulder_pan_joint" type="revolute">
    <origin xyz="0 0 0.1807" rpy="0 0 0"/>
    <parent link="base_link_inertia"/>
    <child link="shoulder_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="330.0" velocity="2.0943951023931953"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <origin xyz="0 0 0" rpy="1.570796327 0 0"/>
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="330.0" velocity="2.0943951023931953"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <origin xyz="-0.6127 0 0" rpy="0 0 0"/>
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150.0" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <origin xyz="-0.57155 0 0.17415" rpy="0 0 0"/>
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="54.0" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <origin xyz="0 -0.11985 -2.458164590756244e-11" rpy="1.570796327 0 0"/>
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="54.0" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <origin xyz="0 0.11655 -2.390480459346185e-11" rpy="1.570796326589793 3.141592653589793 3.141592653589793"/>
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="54.0" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_3_link-ft_frame" type="fixed">
    <origin xyz="0 0 0" rpy="3.141592653589793 0 0"/>
    <parent link="wrist_3_link"/>
    <child link="ft_frame"/>
  </joint>
  <joint name="base_link-base_fixed_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
    <parent link="base_link"/>
    <child link="base"/>
  </joint>
  <joint name="wrist_3-flange" type="fixed">
    <origin xyz="0 0 0" rpy="0 -1.5707963267948966 -1.5707963267948966"/>
    <parent link="wrist_3_link"/>
    <child link="flange"/>
  </joint>
  <joint name="flange-tool0" type="fixed">
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 1.5707963267948966"/>
    <parent link="flange"/>
    <child link="tool0"/>
  </joint>
</robot>
