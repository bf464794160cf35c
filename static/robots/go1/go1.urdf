<?xml version="1.0"?>
<!-- Generated from pawlink-robot's description by `cargo xtask gen-models`: do not edit. -->
<robot name="go1">
  <link name="trunk">
    <inertial><origin xyz="0.0223 0.002 -0.0005" rpy="0 0 0"/><mass value="5.204"/><inertia ixx="0.0168128557" iyy="0.063009565" izz="0.0716547275" ixy="-0.0002296769" ixz="-0.0002945293" iyz="-0.0000418731"/></inertial>
    <visual name="trunk_body"><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.3762 0.0935 0.114"/></geometry><material name="trunk_body_colour"><color rgba="0.16 0.17 0.19 1"/></material></visual>
    <collision name="trunk_body"><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.3762 0.0935 0.114"/></geometry></collision>
    <visual name="trunk_side_right"><origin xyz="0 -0.03 0" rpy="3.141592653589793 1.5707963267948966 3.141592653589793"/><geometry><cylinder radius="0.05" length="0.3"/></geometry><material name="trunk_side_right_colour"><color rgba="0.16 0.17 0.19 1"/></material></visual>
    <visual name="trunk_side_left"><origin xyz="0 0.03 0" rpy="3.141592653589793 1.5707963267948966 3.141592653589793"/><geometry><cylinder radius="0.05" length="0.3"/></geometry><material name="trunk_side_left_colour"><color rgba="0.16 0.17 0.19 1"/></material></visual>
    <visual name="head"><origin xyz="0.2131 0 0.01" rpy="0 0 0"/><geometry><box size="0.05 0.09 0.07"/></geometry><material name="head_colour"><color rgba="0.85 0.55 0.15 1"/></material></visual>
    <visual name="eye_right"><origin xyz="0.238 -0.022 0.022" rpy="0 0 0"/><geometry><sphere radius="0.009"/></geometry><material name="eye_right_colour"><color rgba="0.9 0.95 1 1"/></material></visual>
    <visual name="eye_left"><origin xyz="0.238 0.022 0.022" rpy="0 0 0"/><geometry><sphere radius="0.009"/></geometry><material name="eye_left_colour"><color rgba="0.9 0.95 1 1"/></material></visual>
  </link>
  <link name="imu"/>
  <joint name="imu_fixed" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="imu"/>
  </joint>
  <link name="FR_hip">
    <inertial><origin xyz="-0.0049166 0.00762615 -0.00008865" rpy="0 0 0"/><mass value="0.68"/><inertia ixx="0.00039938" iyy="0.000733419" izz="0.000468422" ixy="0.0000145901" ixz="0.0000012461" iyz="-0.00000157533"/></inertial>
    <visual name="FR_hip_motor"><origin xyz="0 -0.045 0" rpy="-1.5707963267948968 0 0"/><geometry><cylinder radius="0.046" length="0.04"/></geometry><material name="FR_hip_motor_colour"><color rgba="0.35 0.36 0.4 1"/></material></visual>
    <collision name="FR_hip_motor"><origin xyz="0 -0.045 0" rpy="-1.5707963267948968 0 0"/><geometry><cylinder radius="0.046" length="0.04"/></geometry></collision>
  </link>
  <joint name="FR_hip_joint" type="revolute">
    <origin xyz="0.1881 -0.04675 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="FR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.863" upper="0.863" effort="23.7" velocity="30.1"/>
    <dynamics damping="1" friction="0.2"/>
  </joint>
  <link name="FR_thigh">
    <inertial><origin xyz="-0.00304722 0.019315 -0.03050042" rpy="0 0 0"/><mass value="1.009"/><inertia ixx="0.0045988" iyy="0.00468922" izz="0.000817448" ixy="-0.0000613739" ixz="-0.000227529" iyz="-0.000610808"/></inertial>
    <visual name="FR_thigh_shank"><origin xyz="-0.0025 0 -0.1075" rpy="3.141592653589793 0.028563657838760147 3.141592653589793"/><geometry><cylinder radius="0.017" length="0.17507141400011597"/></geometry><material name="FR_thigh_shank_colour"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision name="FR_thigh_shank"><origin xyz="-0.0025 0 -0.1075" rpy="3.141592653589793 0.028563657838760147 3.141592653589793"/><geometry><cylinder radius="0.017" length="0.17507141400011597"/></geometry></collision>
  </link>
  <joint name="FR_thigh_joint" type="revolute">
    <origin xyz="0 -0.08 0" rpy="0 0 0"/>
    <parent link="FR_hip"/>
    <child link="FR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.686" upper="4.501" effort="23.7" velocity="30.1"/>
    <dynamics damping="2" friction="0.2"/>
  </joint>
  <link name="FR_calf">
    <inertial><origin xyz="0.00429862 0.00097668 -0.14619689" rpy="0 0 0"/><mass value="0.195862"/><inertia ixx="0.00148448" iyy="0.00149764" izz="0.0000360683" ixy="-0.000000618827" ixz="-0.0000177209" iyz="-0.00000356626"/></inertial>
    <visual name="FR_calf_shank"><origin xyz="0.004 0 -0.105" rpy="-3.141592653589793 -0.047024131842746134 3.141592653589793"/><geometry><cylinder radius="0.011" length="0.17018813119603848"/></geometry><material name="FR_calf_shank_colour"><color rgba="0.25 0.26 0.29 1"/></material></visual>
    <collision name="FR_calf_shank"><origin xyz="0.004 0 -0.105" rpy="-3.141592653589793 -0.047024131842746134 3.141592653589793"/><geometry><cylinder radius="0.011" length="0.17018813119603848"/></geometry></collision>
    <visual name="FR_foot"><origin xyz="0 0 -0.213" rpy="0 0 0"/><geometry><sphere radius="0.022"/></geometry><material name="FR_foot_colour"><color rgba="0.08 0.08 0.08 1"/></material></visual>
    <collision name="FR_foot"><origin xyz="0 0 -0.213" rpy="0 0 0"/><geometry><sphere radius="0.022"/></geometry></collision>
  </link>
  <joint name="FR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FR_thigh"/>
    <child link="FR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.818" upper="-0.888" effort="35.55" velocity="20.06"/>
    <dynamics damping="2" friction="0.2"/>
  </joint>
  <link name="FR_foot"/>
  <joint name="FR_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FR_calf"/>
    <child link="FR_foot"/>
  </joint>
  <link name="FL_hip">
    <inertial><origin xyz="-0.0049166 -0.00762615 -0.00008865" rpy="0 0 0"/><mass value="0.68"/><inertia ixx="0.00039938" iyy="0.000733419" izz="0.000468422" ixy="-0.0000145901" ixz="0.0000012461" iyz="0.00000157533"/></inertial>
    <visual name="FL_hip_motor"><origin xyz="0 0.045 0" rpy="-1.5707963267948968 0 0"/><geometry><cylinder radius="0.046" length="0.04"/></geometry><material name="FL_hip_motor_colour"><color rgba="0.35 0.36 0.4 1"/></material></visual>
    <collision name="FL_hip_motor"><origin xyz="0 0.045 0" rpy="-1.5707963267948968 0 0"/><geometry><cylinder radius="0.046" length="0.04"/></geometry></collision>
  </link>
  <joint name="FL_hip_joint" type="revolute">
    <origin xyz="0.1881 0.04675 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="FL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.863" upper="0.863" effort="23.7" velocity="30.1"/>
    <dynamics damping="1" friction="0.2"/>
  </joint>
  <link name="FL_thigh">
    <inertial><origin xyz="-0.00304722 -0.019315 -0.03050042" rpy="0 0 0"/><mass value="1.009"/><inertia ixx="0.0045988" iyy="0.00468922" izz="0.000817448" ixy="0.0000613739" ixz="-0.000227529" iyz="0.000610808"/></inertial>
    <visual name="FL_thigh_shank"><origin xyz="-0.0025 0 -0.1075" rpy="3.141592653589793 0.028563657838760147 3.141592653589793"/><geometry><cylinder radius="0.017" length="0.17507141400011597"/></geometry><material name="FL_thigh_shank_colour"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision name="FL_thigh_shank"><origin xyz="-0.0025 0 -0.1075" rpy="3.141592653589793 0.028563657838760147 3.141592653589793"/><geometry><cylinder radius="0.017" length="0.17507141400011597"/></geometry></collision>
  </link>
  <joint name="FL_thigh_joint" type="revolute">
    <origin xyz="0 0.08 0" rpy="0 0 0"/>
    <parent link="FL_hip"/>
    <child link="FL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.686" upper="4.501" effort="23.7" velocity="30.1"/>
    <dynamics damping="2" friction="0.2"/>
  </joint>
  <link name="FL_calf">
    <inertial><origin xyz="0.00429862 -0.00097668 -0.14619689" rpy="0 0 0"/><mass value="0.195862"/><inertia ixx="0.00148448" iyy="0.00149764" izz="0.0000360683" ixy="0.000000618827" ixz="-0.0000177209" iyz="0.00000356626"/></inertial>
    <visual name="FL_calf_shank"><origin xyz="0.004 0 -0.105" rpy="-3.141592653589793 -0.047024131842746134 3.141592653589793"/><geometry><cylinder radius="0.011" length="0.17018813119603848"/></geometry><material name="FL_calf_shank_colour"><color rgba="0.25 0.26 0.29 1"/></material></visual>
    <collision name="FL_calf_shank"><origin xyz="0.004 0 -0.105" rpy="-3.141592653589793 -0.047024131842746134 3.141592653589793"/><geometry><cylinder radius="0.011" length="0.17018813119603848"/></geometry></collision>
    <visual name="FL_foot"><origin xyz="0 0 -0.213" rpy="0 0 0"/><geometry><sphere radius="0.022"/></geometry><material name="FL_foot_colour"><color rgba="0.08 0.08 0.08 1"/></material></visual>
    <collision name="FL_foot"><origin xyz="0 0 -0.213" rpy="0 0 0"/><geometry><sphere radius="0.022"/></geometry></collision>
  </link>
  <joint name="FL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FL_thigh"/>
    <child link="FL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.818" upper="-0.888" effort="35.55" velocity="20.06"/>
    <dynamics damping="2" friction="0.2"/>
  </joint>
  <link name="FL_foot"/>
  <joint name="FL_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FL_calf"/>
    <child link="FL_foot"/>
  </joint>
  <link name="RR_hip">
    <inertial><origin xyz="0.0049166 0.00762615 -0.00008865" rpy="0 0 0"/><mass value="0.68"/><inertia ixx="0.00039938" iyy="0.000733419" izz="0.000468422" ixy="-0.0000145901" ixz="-0.0000012461" iyz="-0.00000157533"/></inertial>
    <visual name="RR_hip_motor"><origin xyz="0 -0.045 0" rpy="-1.5707963267948968 0 0"/><geometry><cylinder radius="0.046" length="0.04"/></geometry><material name="RR_hip_motor_colour"><color rgba="0.35 0.36 0.4 1"/></material></visual>
    <collision name="RR_hip_motor"><origin xyz="0 -0.045 0" rpy="-1.5707963267948968 0 0"/><geometry><cylinder radius="0.046" length="0.04"/></geometry></collision>
  </link>
  <joint name="RR_hip_joint" type="revolute">
    <origin xyz="-0.1881 -0.04675 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="RR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.863" upper="0.863" effort="23.7" velocity="30.1"/>
    <dynamics damping="1" friction="0.2"/>
  </joint>
  <link name="RR_thigh">
    <inertial><origin xyz="-0.00304722 0.019315 -0.03050042" rpy="0 0 0"/><mass value="1.009"/><inertia ixx="0.0045988" iyy="0.00468922" izz="0.000817448" ixy="-0.0000613739" ixz="-0.000227529" iyz="-0.000610808"/></inertial>
    <visual name="RR_thigh_shank"><origin xyz="-0.0025 0 -0.1075" rpy="3.141592653589793 0.028563657838760147 3.141592653589793"/><geometry><cylinder radius="0.017" length="0.17507141400011597"/></geometry><material name="RR_thigh_shank_colour"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision name="RR_thigh_shank"><origin xyz="-0.0025 0 -0.1075" rpy="3.141592653589793 0.028563657838760147 3.141592653589793"/><geometry><cylinder radius="0.017" length="0.17507141400011597"/></geometry></collision>
  </link>
  <joint name="RR_thigh_joint" type="revolute">
    <origin xyz="0 -0.08 0" rpy="0 0 0"/>
    <parent link="RR_hip"/>
    <child link="RR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.686" upper="4.501" effort="23.7" velocity="30.1"/>
    <dynamics damping="2" friction="0.2"/>
  </joint>
  <link name="RR_calf">
    <inertial><origin xyz="0.00429862 0.00097668 -0.14619689" rpy="0 0 0"/><mass value="0.195862"/><inertia ixx="0.00148448" iyy="0.00149764" izz="0.0000360683" ixy="-0.000000618827" ixz="-0.0000177209" iyz="-0.00000356626"/></inertial>
    <visual name="RR_calf_shank"><origin xyz="0.004 0 -0.105" rpy="-3.141592653589793 -0.047024131842746134 3.141592653589793"/><geometry><cylinder radius="0.011" length="0.17018813119603848"/></geometry><material name="RR_calf_shank_colour"><color rgba="0.25 0.26 0.29 1"/></material></visual>
    <collision name="RR_calf_shank"><origin xyz="0.004 0 -0.105" rpy="-3.141592653589793 -0.047024131842746134 3.141592653589793"/><geometry><cylinder radius="0.011" length="0.17018813119603848"/></geometry></collision>
    <visual name="RR_foot"><origin xyz="0 0 -0.213" rpy="0 0 0"/><geometry><sphere radius="0.022"/></geometry><material name="RR_foot_colour"><color rgba="0.08 0.08 0.08 1"/></material></visual>
    <collision name="RR_foot"><origin xyz="0 0 -0.213" rpy="0 0 0"/><geometry><sphere radius="0.022"/></geometry></collision>
  </link>
  <joint name="RR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RR_thigh"/>
    <child link="RR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.818" upper="-0.888" effort="35.55" velocity="20.06"/>
    <dynamics damping="2" friction="0.2"/>
  </joint>
  <link name="RR_foot"/>
  <joint name="RR_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RR_calf"/>
    <child link="RR_foot"/>
  </joint>
  <link name="RL_hip">
    <inertial><origin xyz="0.0049166 -0.00762615 -0.00008865" rpy="0 0 0"/><mass value="0.68"/><inertia ixx="0.00039938" iyy="0.000733419" izz="0.000468422" ixy="0.0000145901" ixz="-0.0000012461" iyz="0.00000157533"/></inertial>
    <visual name="RL_hip_motor"><origin xyz="0 0.045 0" rpy="-1.5707963267948968 0 0"/><geometry><cylinder radius="0.046" length="0.04"/></geometry><material name="RL_hip_motor_colour"><color rgba="0.35 0.36 0.4 1"/></material></visual>
    <collision name="RL_hip_motor"><origin xyz="0 0.045 0" rpy="-1.5707963267948968 0 0"/><geometry><cylinder radius="0.046" length="0.04"/></geometry></collision>
  </link>
  <joint name="RL_hip_joint" type="revolute">
    <origin xyz="-0.1881 0.04675 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="RL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.863" upper="0.863" effort="23.7" velocity="30.1"/>
    <dynamics damping="1" friction="0.2"/>
  </joint>
  <link name="RL_thigh">
    <inertial><origin xyz="-0.00304722 -0.019315 -0.03050042" rpy="0 0 0"/><mass value="1.009"/><inertia ixx="0.0045988" iyy="0.00468922" izz="0.000817448" ixy="0.0000613739" ixz="-0.000227529" iyz="0.000610808"/></inertial>
    <visual name="RL_thigh_shank"><origin xyz="-0.0025 0 -0.1075" rpy="3.141592653589793 0.028563657838760147 3.141592653589793"/><geometry><cylinder radius="0.017" length="0.17507141400011597"/></geometry><material name="RL_thigh_shank_colour"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision name="RL_thigh_shank"><origin xyz="-0.0025 0 -0.1075" rpy="3.141592653589793 0.028563657838760147 3.141592653589793"/><geometry><cylinder radius="0.017" length="0.17507141400011597"/></geometry></collision>
  </link>
  <joint name="RL_thigh_joint" type="revolute">
    <origin xyz="0 0.08 0" rpy="0 0 0"/>
    <parent link="RL_hip"/>
    <child link="RL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.686" upper="4.501" effort="23.7" velocity="30.1"/>
    <dynamics damping="2" friction="0.2"/>
  </joint>
  <link name="RL_calf">
    <inertial><origin xyz="0.00429862 -0.00097668 -0.14619689" rpy="0 0 0"/><mass value="0.195862"/><inertia ixx="0.00148448" iyy="0.00149764" izz="0.0000360683" ixy="0.000000618827" ixz="-0.0000177209" iyz="0.00000356626"/></inertial>
    <visual name="RL_calf_shank"><origin xyz="0.004 0 -0.105" rpy="-3.141592653589793 -0.047024131842746134 3.141592653589793"/><geometry><cylinder radius="0.011" length="0.17018813119603848"/></geometry><material name="RL_calf_shank_colour"><color rgba="0.25 0.26 0.29 1"/></material></visual>
    <collision name="RL_calf_shank"><origin xyz="0.004 0 -0.105" rpy="-3.141592653589793 -0.047024131842746134 3.141592653589793"/><geometry><cylinder radius="0.011" length="0.17018813119603848"/></geometry></collision>
    <visual name="RL_foot"><origin xyz="0 0 -0.213" rpy="0 0 0"/><geometry><sphere radius="0.022"/></geometry><material name="RL_foot_colour"><color rgba="0.08 0.08 0.08 1"/></material></visual>
    <collision name="RL_foot"><origin xyz="0 0 -0.213" rpy="0 0 0"/><geometry><sphere radius="0.022"/></geometry></collision>
  </link>
  <joint name="RL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RL_thigh"/>
    <child link="RL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.818" upper="-0.888" effort="35.55" velocity="20.06"/>
    <dynamics damping="2" friction="0.2"/>
  </joint>
  <link name="RL_foot"/>
  <joint name="RL_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RL_calf"/>
    <child link="RL_foot"/>
  </joint>
</robot>
