<?xml version="1.0"?>
<!-- Unitree A1, written for drake-a1 from the published a1_description parameters
     (masses, centres of mass, inertias, joint placements and limits); primitive geometry only.
     Legs FR, FL, RR, RL; joints hip (axis x), thigh (axis y), calf (axis y). -->
<robot name="a1" xmlns:drake="http://drake.mit.edu">
  <link name="trunk">
    <inertial>
      <origin xyz="0 0.0041 -0.0005" rpy="0 0 0"/>
      <mass value="6"/>
      <inertia ixx="0.0158533" ixy="0" ixz="0" iyy="0.0377999" iyz="0" izz="0.0456542"/>
    </inertial>
    <visual name="trunk_visual">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.267 0.194 0.114"/></geometry>
      <material name="silver"><color rgba="0.75 0.75 0.78 1"/></material>
    </visual>
    <collision name="trunk_collision">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.267 0.194 0.114"/></geometry>
    </collision>
  </link>
  <link name="FR_hip">
    <inertial>
      <origin xyz="-0.003311 -0.000635 3.1e-05" rpy="0 0 0"/>
      <mass value="0.696"/>
      <inertia ixx="0.000469246" ixy="0" ixz="0" iyy="0.00080749" iyz="0" izz="0.000552929"/>
    </inertial>
    <visual name="FR_hip_visual">
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
      <material name="dark"><color rgba="0.15 0.15 0.17 1"/></material>
    </visual>
  </link>
  <link name="FR_thigh">
    <inertial>
      <origin xyz="-0.003237 0.022327 -0.027326" rpy="0 0 0"/>
      <mass value="1.013"/>
      <inertia ixx="0.00552906" ixy="0" ixz="0.000343869" iyy="0.00513934" iyz="0" izz="0.00136779"/>
    </inertial>
    <visual name="FR_thigh_visual">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.034 0.0245 0.2"/></geometry>
      <material name="dark"><color rgba="0.15 0.15 0.17 1"/></material>
    </visual>
    <collision name="FR_thigh_collision">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.034 0.0245 0.2"/></geometry>
    </collision>
  </link>
  <link name="FR_calf">
    <inertial>
      <origin xyz="0.006435 0 -0.107388" rpy="0 0 0"/>
      <mass value="0.166"/>
      <inertia ixx="0.00299797" ixy="0" ixz="-0.000141163" iyy="0.00301402" iyz="0" izz="3.2426e-05"/>
    </inertial>
    <visual name="FR_calf_visual">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.2"/></geometry>
      <material name="silver"><color rgba="0.75 0.75 0.78 1"/></material>
    </visual>
    <collision name="FR_calf_collision">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.2"/></geometry>
    </collision>
  </link>
  <link name="FR_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="9.6e-06" iyz="0" izz="9.6e-06"/>
    </inertial>
    <visual name="FR_foot_visual">
      <origin xyz="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="orange"><color rgba="0.95 0.45 0.1 1"/></material>
    </visual>
    <collision name="FR_foot_collision">
      <origin xyz="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <drake:proximity_properties>
        <drake:mu_dynamic value="0.8"/>
        <drake:mu_static value="0.8"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <joint name="FR_hip_joint" type="revolute">
    <origin xyz="0.1805 -0.047 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="FR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.802851" upper="0.802851" effort="33.5" velocity="21"/>
  </joint>
  <transmission name="FR_hip_joint_transmission" type="SimpleTransmission">
    <joint name="FR_hip_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="FR_hip_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <joint name="FR_thigh_joint" type="revolute">
    <origin xyz="0 -0.0838 0" rpy="0 0 0"/>
    <parent link="FR_hip"/>
    <child link="FR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0472" upper="4.18879" effort="33.5" velocity="21"/>
  </joint>
  <transmission name="FR_thigh_joint_transmission" type="SimpleTransmission">
    <joint name="FR_thigh_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="FR_thigh_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <joint name="FR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <parent link="FR_thigh"/>
    <child link="FR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.69653" upper="-0.916298" effort="33.5" velocity="21"/>
  </joint>
  <transmission name="FR_calf_joint_transmission" type="SimpleTransmission">
    <joint name="FR_calf_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="FR_calf_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <joint name="FR_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <parent link="FR_calf"/>
    <child link="FR_foot"/>
  </joint>
  <link name="FL_hip">
    <inertial>
      <origin xyz="-0.003311 0.000635 3.1e-05" rpy="0 0 0"/>
      <mass value="0.696"/>
      <inertia ixx="0.000469246" ixy="0" ixz="0" iyy="0.00080749" iyz="0" izz="0.000552929"/>
    </inertial>
    <visual name="FL_hip_visual">
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
      <material name="dark"><color rgba="0.15 0.15 0.17 1"/></material>
    </visual>
  </link>
  <link name="FL_thigh">
    <inertial>
      <origin xyz="-0.003237 -0.022327 -0.027326" rpy="0 0 0"/>
      <mass value="1.013"/>
      <inertia ixx="0.00552906" ixy="0" ixz="0.000343869" iyy="0.00513934" iyz="0" izz="0.00136779"/>
    </inertial>
    <visual name="FL_thigh_visual">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.034 0.0245 0.2"/></geometry>
      <material name="dark"><color rgba="0.15 0.15 0.17 1"/></material>
    </visual>
    <collision name="FL_thigh_collision">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.034 0.0245 0.2"/></geometry>
    </collision>
  </link>
  <link name="FL_calf">
    <inertial>
      <origin xyz="0.006435 0 -0.107388" rpy="0 0 0"/>
      <mass value="0.166"/>
      <inertia ixx="0.00299797" ixy="0" ixz="-0.000141163" iyy="0.00301402" iyz="0" izz="3.2426e-05"/>
    </inertial>
    <visual name="FL_calf_visual">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.2"/></geometry>
      <material name="silver"><color rgba="0.75 0.75 0.78 1"/></material>
    </visual>
    <collision name="FL_calf_collision">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.2"/></geometry>
    </collision>
  </link>
  <link name="FL_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="9.6e-06" iyz="0" izz="9.6e-06"/>
    </inertial>
    <visual name="FL_foot_visual">
      <origin xyz="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="orange"><color rgba="0.95 0.45 0.1 1"/></material>
    </visual>
    <collision name="FL_foot_collision">
      <origin xyz="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <drake:proximity_properties>
        <drake:mu_dynamic value="0.8"/>
        <drake:mu_static value="0.8"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <joint name="FL_hip_joint" type="revolute">
    <origin xyz="0.1805 0.047 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="FL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.802851" upper="0.802851" effort="33.5" velocity="21"/>
  </joint>
  <transmission name="FL_hip_joint_transmission" type="SimpleTransmission">
    <joint name="FL_hip_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="FL_hip_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <joint name="FL_thigh_joint" type="revolute">
    <origin xyz="0 0.0838 0" rpy="0 0 0"/>
    <parent link="FL_hip"/>
    <child link="FL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0472" upper="4.18879" effort="33.5" velocity="21"/>
  </joint>
  <transmission name="FL_thigh_joint_transmission" type="SimpleTransmission">
    <joint name="FL_thigh_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="FL_thigh_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <joint name="FL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <parent link="FL_thigh"/>
    <child link="FL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.69653" upper="-0.916298" effort="33.5" velocity="21"/>
  </joint>
  <transmission name="FL_calf_joint_transmission" type="SimpleTransmission">
    <joint name="FL_calf_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="FL_calf_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <joint name="FL_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <parent link="FL_calf"/>
    <child link="FL_foot"/>
  </joint>
  <link name="RR_hip">
    <inertial>
      <origin xyz="0.003311 -0.000635 3.1e-05" rpy="0 0 0"/>
      <mass value="0.696"/>
      <inertia ixx="0.000469246" ixy="0" ixz="0" iyy="0.00080749" iyz="0" izz="0.000552929"/>
    </inertial>
    <visual name="RR_hip_visual">
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
      <material name="dark"><color rgba="0.15 0.15 0.17 1"/></material>
    </visual>
  </link>
  <link name="RR_thigh">
    <inertial>
      <origin xyz="-0.003237 0.022327 -0.027326" rpy="0 0 0"/>
      <mass value="1.013"/>
      <inertia ixx="0.00552906" ixy="0" ixz="0.000343869" iyy="0.00513934" iyz="0" izz="0.00136779"/>
    </inertial>
    <visual name="RR_thigh_visual">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.034 0.0245 0.2"/></geometry>
      <material name="dark"><color rgba="0.15 0.15 0.17 1"/></material>
    </visual>
    <collision name="RR_thigh_collision">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.034 0.0245 0.2"/></geometry>
    </collision>
  </link>
  <link name="RR_calf">
    <inertial>
      <origin xyz="0.006435 0 -0.107388" rpy="0 0 0"/>
      <mass value="0.166"/>
      <inertia ixx="0.00299797" ixy="0" ixz="-0.000141163" iyy="0.00301402" iyz="0" izz="3.2426e-05"/>
    </inertial>
    <visual name="RR_calf_visual">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.2"/></geometry>
      <material name="silver"><color rgba="0.75 0.75 0.78 1"/></material>
    </visual>
    <collision name="RR_calf_collision">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.2"/></geometry>
    </collision>
  </link>
  <link name="RR_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="9.6e-06" iyz="0" izz="9.6e-06"/>
    </inertial>
    <visual name="RR_foot_visual">
      <origin xyz="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="orange"><color rgba="0.95 0.45 0.1 1"/></material>
    </visual>
    <collision name="RR_foot_collision">
      <origin xyz="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <drake:proximity_properties>
        <drake:mu_dynamic value="0.8"/>
        <drake:mu_static value="0.8"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <joint name="RR_hip_joint" type="revolute">
    <origin xyz="-0.1805 -0.047 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="RR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.802851" upper="0.802851" effort="33.5" velocity="21"/>
  </joint>
  <transmission name="RR_hip_joint_transmission" type="SimpleTransmission">
    <joint name="RR_hip_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="RR_hip_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <joint name="RR_thigh_joint" type="revolute">
    <origin xyz="0 -0.0838 0" rpy="0 0 0"/>
    <parent link="RR_hip"/>
    <child link="RR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0472" upper="4.18879" effort="33.5" velocity="21"/>
  </joint>
  <transmission name="RR_thigh_joint_transmission" type="SimpleTransmission">
    <joint name="RR_thigh_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="RR_thigh_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <joint name="RR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <parent link="RR_thigh"/>
    <child link="RR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.69653" upper="-0.916298" effort="33.5" velocity="21"/>
  </joint>
  <transmission name="RR_calf_joint_transmission" type="SimpleTransmission">
    <joint name="RR_calf_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="RR_calf_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <joint name="RR_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <parent link="RR_calf"/>
    <child link="RR_foot"/>
  </joint>
  <link name="RL_hip">
    <inertial>
      <origin xyz="0.003311 0.000635 3.1e-05" rpy="0 0 0"/>
      <mass value="0.696"/>
      <inertia ixx="0.000469246" ixy="0" ixz="0" iyy="0.00080749" iyz="0" izz="0.000552929"/>
    </inertial>
    <visual name="RL_hip_visual">
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
      <material name="dark"><color rgba="0.15 0.15 0.17 1"/></material>
    </visual>
  </link>
  <link name="RL_thigh">
    <inertial>
      <origin xyz="-0.003237 -0.022327 -0.027326" rpy="0 0 0"/>
      <mass value="1.013"/>
      <inertia ixx="0.00552906" ixy="0" ixz="0.000343869" iyy="0.00513934" iyz="0" izz="0.00136779"/>
    </inertial>
    <visual name="RL_thigh_visual">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.034 0.0245 0.2"/></geometry>
      <material name="dark"><color rgba="0.15 0.15 0.17 1"/></material>
    </visual>
    <collision name="RL_thigh_collision">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.034 0.0245 0.2"/></geometry>
    </collision>
  </link>
  <link name="RL_calf">
    <inertial>
      <origin xyz="0.006435 0 -0.107388" rpy="0 0 0"/>
      <mass value="0.166"/>
      <inertia ixx="0.00299797" ixy="0" ixz="-0.000141163" iyy="0.00301402" iyz="0" izz="3.2426e-05"/>
    </inertial>
    <visual name="RL_calf_visual">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.2"/></geometry>
      <material name="silver"><color rgba="0.75 0.75 0.78 1"/></material>
    </visual>
    <collision name="RL_calf_collision">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.2"/></geometry>
    </collision>
  </link>
  <link name="RL_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="9.6e-06" iyz="0" izz="9.6e-06"/>
    </inertial>
    <visual name="RL_foot_visual">
      <origin xyz="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="orange"><color rgba="0.95 0.45 0.1 1"/></material>
    </visual>
    <collision name="RL_foot_collision">
      <origin xyz="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <drake:proximity_properties>
        <drake:mu_dynamic value="0.8"/>
        <drake:mu_static value="0.8"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <joint name="RL_hip_joint" type="revolute">
    <origin xyz="-0.1805 0.047 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="RL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.802851" upper="0.802851" effort="33.5" velocity="21"/>
  </joint>
  <transmission name="RL_hip_joint_transmission" type="SimpleTransmission">
    <joint name="RL_hip_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="RL_hip_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <joint name="RL_thigh_joint" type="revolute">
    <origin xyz="0 0.0838 0" rpy="0 0 0"/>
    <parent link="RL_hip"/>
    <child link="RL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0472" upper="4.18879" effort="33.5" velocity="21"/>
  </joint>
  <transmission name="RL_thigh_joint_transmission" type="SimpleTransmission">
    <joint name="RL_thigh_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="RL_thigh_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <joint name="RL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <parent link="RL_thigh"/>
    <child link="RL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.69653" upper="-0.916298" effort="33.5" velocity="21"/>
  </joint>
  <transmission name="RL_calf_joint_transmission" type="SimpleTransmission">
    <joint name="RL_calf_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="RL_calf_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <joint name="RL_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <parent link="RL_calf"/>
    <child link="RL_foot"/>
  </joint>
</robot>
