<?xml version="1.0"?>
<!-- Franka Emika Panda (arm and hand) for Kinecorr, written by the Kinecorr authors from published figures:
     joint origins, axes, limits and link masses of the public franka_ros / example-robot-data description,
     the same numbers as its modified-DH table (d1 0.333, d3 0.316, a3 0.0825, a4 -0.0825, d5 0.384,
     a6 0.088, flange 0.107, TCP 0.1034 beyond the flange).
     Simplified: collision and visual geometry are our own primitive shapes (cylinders and boxes, radius about
     0.06 m on the arm, no meshes) placed between the joint centres; each inertial is a rough estimate of our
     own, the centre of mass at the volume centroid of the link's shapes and a diagonal inertia of a solid
     cylinder (a box for the hand and fingers) of the link's mass sized like its main shape, not the
     manufacturer's identified inertias. panda_link8 (flange) and panda_hand_tcp are massless frames.
     Frames: panda_link0 on the mounting surface, z up; at zero configuration the arm stands upright. -->
<robot name="panda">
  <!-- Base: from the mounting surface to the bottom of link1's column. -->
  <link name="panda_link0">
    <inertial>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <mass value="0.63"/>
      <inertia ixx="0.001596" ixy="0" ixz="0" iyy="0.001596" iyz="0" izz="0.001134"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.14"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.14"/>
      </geometry>
    </collision>
  </link>
  <!-- Column up to the shoulder, and the joint-2 housing (axis along y) at the origin. -->
  <link name="panda_link1">
    <inertial>
      <origin xyz="0 0 -0.0595032" rpy="0 0 0"/>
      <mass value="4.97"/>
      <inertia ixx="0.0199003" ixy="0" ixz="0" iyy="0.0199003" iyz="0" izz="0.008946"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0965" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.193"/>
      </geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.12"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.0965" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.193"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.12"/>
      </geometry>
    </collision>
  </link>
  <!-- Joint-2 housing, and the lower half of the upper arm towards joint 3 (along -y). -->
  <link name="panda_link2">
    <inertial>
      <origin xyz="0 -0.0448993 0" rpy="0 0 0"/>
      <mass value="0.65"/>
      <inertia ixx="0.00193722" ixy="0" ixz="0" iyy="0.00117" iyz="0" izz="0.00193722"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.12"/>
      </geometry>
    </visual>
    <visual>
      <origin xyz="0 -0.079 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.158"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.12"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.079 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.158"/>
      </geometry>
    </collision>
  </link>
  <!-- Upper half of the upper arm (joint 2 lies at z = -0.316), and the elbow housing around joint 4. -->
  <link name="panda_link3">
    <inertial>
      <origin xyz="0.0356115 0 -0.0448993" rpy="0 0 0"/>
      <mass value="3.23"/>
      <inertia ixx="0.00962648" ixy="0" ixz="0" iyy="0.00962648" iyz="0" izz="0.005814"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.079" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.158"/>
      </geometry>
    </visual>
    <visual>
      <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.12"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.079" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.158"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.12"/>
      </geometry>
    </collision>
  </link>
  <!-- Elbow housing around joint 4, and the start of the forearm (x = -0.0825, towards joint 5 along +y). -->
  <link name="panda_link4">
    <inertial>
      <origin xyz="-0.04125 0.03 0" rpy="0 0 0"/>
      <mass value="3.59"/>
      <inertia ixx="0.007539" ixy="0" ixz="0" iyy="0.007539" iyz="0" izz="0.006462"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.12"/>
      </geometry>
    </visual>
    <visual>
      <origin xyz="-0.0825 0.06 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.12"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.12"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="-0.0825 0.06 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.12"/>
      </geometry>
    </collision>
  </link>
  <!-- Forearm along joint 5's axis; the elbow lies at z = -0.384, the wrist (joint 6) at the origin. -->
  <link name="panda_link5">
    <inertial>
      <origin xyz="0 0 -0.17" rpy="0 0 0"/>
      <mass value="1.23"/>
      <inertia ixx="0.008036" ixy="0" ixz="0" iyy="0.008036" iyz="0" izz="0.002214"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.17" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.26"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.17" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.26"/>
      </geometry>
    </collision>
  </link>
  <!-- Wrist housing around joint 6, and the arm to joint 7 at x = 0.088. -->
  <link name="panda_link6">
    <inertial>
      <origin xyz="0.0148466 0 0" rpy="0 0 0"/>
      <mass value="1.67"/>
      <inertia ixx="0.003507" ixy="0" ixz="0" iyy="0.003507" iyz="0" izz="0.003006"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.12"/>
      </geometry>
    </visual>
    <visual>
      <origin xyz="0.044 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.088"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.12"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="0.044 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.088"/>
      </geometry>
    </collision>
  </link>
  <!-- Joint-7 housing up to the flange at z = 0.107. -->
  <link name="panda_link7">
    <inertial>
      <origin xyz="0 0 0.0285" rpy="0 0 0"/>
      <mass value="0.74"/>
      <inertia ixx="0.00198252" ixy="0" ixz="0" iyy="0.00198252" iyz="0" izz="0.000925"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0285" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.157"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.0285" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.157"/>
      </geometry>
    </collision>
  </link>
  <!-- Flange frame: massless, no shape. -->
  <link name="panda_link8"/>
  <!-- Gripper body; the fingers slide along its y axis. -->
  <link name="panda_hand">
    <inertial>
      <origin xyz="0 0 0.029" rpy="0 0 0"/>
      <mass value="0.73"/>
      <inertia ixx="0.00273628" ixy="0" ixz="0" iyy="0.000446091" iyz="0" izz="0.00277309"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.029" rpy="0 0 0"/>
      <geometry>
        <box size="0.063 0.204 0.058"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.029" rpy="0 0 0"/>
      <geometry>
        <box size="0.063 0.204 0.058"/>
      </geometry>
    </collision>
  </link>
  <!-- Tool centre point between the fingertips: massless, no shape. -->
  <link name="panda_hand_tcp"/>
  <link name="panda_leftfinger">
    <inertial>
      <origin xyz="0 0.01 0.025" rpy="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="3.625e-06" ixy="0" ixz="0" iyy="3.625e-06" iyz="0" izz="1e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0.01 0.025" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.05"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0.01 0.025" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.05"/>
      </geometry>
    </collision>
  </link>
  <link name="panda_rightfinger">
    <inertial>
      <origin xyz="0 -0.01 0.025" rpy="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="3.625e-06" ixy="0" ixz="0" iyy="3.625e-06" iyz="0" izz="1e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.01 0.025" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.05"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 -0.01 0.025" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.05"/>
      </geometry>
    </collision>
  </link>
  <joint name="panda_joint1" type="revolute">
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87.0" velocity="2.175"/>
  </joint>
  <joint name="panda_joint2" type="revolute">
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87.0" velocity="2.175"/>
  </joint>
  <joint name="panda_joint3" type="revolute">
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87.0" velocity="2.175"/>
  </joint>
  <joint name="panda_joint4" type="revolute">
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87.0" velocity="2.175"/>
  </joint>
  <joint name="panda_joint5" type="revolute">
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12.0" velocity="2.61"/>
  </joint>
  <joint name="panda_joint6" type="revolute">
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12.0" velocity="2.61"/>
  </joint>
  <joint name="panda_joint7" type="revolute">
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12.0" velocity="2.61"/>
  </joint>
  <joint name="panda_joint8" type="fixed">
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
  </joint>
  <joint name="panda_hand_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
    <parent link="panda_link8"/>
    <child link="panda_hand"/>
  </joint>
  <joint name="panda_hand_tcp_joint" type="fixed">
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
    <parent link="panda_hand"/>
    <child link="panda_hand_tcp"/>
  </joint>
  <joint name="panda_finger_joint1" type="prismatic">
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <parent link="panda_hand"/>
    <child link="panda_leftfinger"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.04" effort="100" velocity="0.2"/>
  </joint>
  <joint name="panda_finger_joint2" type="prismatic">
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <parent link="panda_hand"/>
    <child link="panda_rightfinger"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.04" effort="100" velocity="0.2"/>
    <mimic joint="panda_finger_joint1"/>
  </joint>
</robot>
