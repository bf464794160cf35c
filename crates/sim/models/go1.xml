<!-- Generated from pawlink-robot's description by `cargo xtask gen-models`: do not edit. -->
<mujoco model="go1">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="100"/>
  <default>
    <default class="go1">
      <joint armature="0.01" frictionloss="0.2"/>
      <motor ctrllimited="true"/>
      <site group="5" rgba="1 0 0 0.3"/>
      <default class="collision"><geom contype="2" conaffinity="1" condim="3" friction="0.6"/></default>
      <default class="foot"><geom contype="2" conaffinity="1" condim="3" priority="1" friction="0.8 0.02 0.01"/></default>
      <default class="visual"><geom contype="0" conaffinity="0" group="2"/></default>
    </default>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8" texuniform="true"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="1" conaffinity="2" condim="3" friction="0.8"/>
    <body name="trunk" pos="0 0 0.3" childclass="go1">
      <freejoint name="root"/>
      <inertial pos="0.0223 0.002 -0.0005" mass="5.204" fullinertia="0.0168128557 0.063009565 0.0716547275 -0.0002296769 -0.0002945293 -0.0000418731"/>
      <geom name="trunk_body" class="collision" type="box" size="0.1881 0.04675 0.057" pos="0 0 0" quat="1 0 0 0" rgba="0.16 0.17 0.19 1"/>
      <geom name="trunk_side_right" class="visual" type="cylinder" size="0.05 0.15" pos="0 -0.03 0" quat="0.7071067811865476 0 0.7071067811865476 0" rgba="0.16 0.17 0.19 1"/>
      <geom name="trunk_side_left" class="visual" type="cylinder" size="0.05 0.15" pos="0 0.03 0" quat="0.7071067811865476 0 0.7071067811865476 0" rgba="0.16 0.17 0.19 1"/>
      <geom name="head" class="visual" type="box" size="0.025 0.045 0.035" pos="0.2131 0 0.01" quat="1 0 0 0" rgba="0.85 0.55 0.15 1"/>
      <geom name="eye_right" class="visual" type="sphere" size="0.009" pos="0.238 -0.022 0.022" rgba="0.9 0.95 1 1"/>
      <geom name="eye_left" class="visual" type="sphere" size="0.009" pos="0.238 0.022 0.022" rgba="0.9 0.95 1 1"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      <body name="FR_hip" pos="0.1881 -0.04675 0">
        <joint name="FR_hip_joint" axis="1 0 0" range="-0.863 0.863" damping="1"/>
        <inertial pos="-0.0049166 0.00762615 -0.00008865" mass="0.68" fullinertia="0.00039938 0.000733419 0.000468422 0.0000145901 0.0000012461 -0.00000157533"/>
        <geom name="FR_hip_motor" class="collision" type="cylinder" size="0.046 0.02" pos="0 -0.045 0" quat="0.7071067811865476 -0.7071067811865476 0 0" rgba="0.35 0.36 0.4 1"/>
        <body name="FR_thigh" pos="0 -0.08 0">
          <joint name="FR_thigh_joint" axis="0 1 0" range="-0.686 4.501" damping="2"/>
          <inertial pos="-0.00304722 0.019315 -0.03050042" mass="1.009" fullinertia="0.0045988 0.00468922 0.000817448 -0.0000613739 -0.000227529 -0.000610808"/>
          <geom name="FR_thigh_shank" class="collision" type="capsule" size="0.017" fromto="-0.005 0 -0.02 0 0 -0.195" rgba="0.8 0.8 0.82 1"/>
          <body name="FR_calf" pos="0 0 -0.213">
            <joint name="FR_calf_joint" axis="0 1 0" range="-2.818 -0.888" damping="2"/>
            <inertial pos="0.00429862 0.00097668 -0.14619689" mass="0.195862" fullinertia="0.00148448 0.00149764 0.0000360683 -0.000000618827 -0.0000177209 -0.00000356626"/>
            <geom name="FR_calf_shank" class="collision" type="capsule" size="0.011" fromto="0.008 0 -0.02 0 0 -0.19" rgba="0.25 0.26 0.29 1"/>
            <geom name="FR_foot" class="foot" type="sphere" size="0.022" pos="0 0 -0.213" rgba="0.08 0.08 0.08 1"/>
            <site name="FR_foot" pos="0 0 -0.213" size="0.03"/>
          </body>
        </body>
      </body>
      <body name="FL_hip" pos="0.1881 0.04675 0">
        <joint name="FL_hip_joint" axis="1 0 0" range="-0.863 0.863" damping="1"/>
        <inertial pos="-0.0049166 -0.00762615 -0.00008865" mass="0.68" fullinertia="0.00039938 0.000733419 0.000468422 -0.0000145901 0.0000012461 0.00000157533"/>
        <geom name="FL_hip_motor" class="collision" type="cylinder" size="0.046 0.02" pos="0 0.045 0" quat="0.7071067811865476 -0.7071067811865476 0 0" rgba="0.35 0.36 0.4 1"/>
        <body name="FL_thigh" pos="0 0.08 0">
          <joint name="FL_thigh_joint" axis="0 1 0" range="-0.686 4.501" damping="2"/>
          <inertial pos="-0.00304722 -0.019315 -0.03050042" mass="1.009" fullinertia="0.0045988 0.00468922 0.000817448 0.0000613739 -0.000227529 0.000610808"/>
          <geom name="FL_thigh_shank" class="collision" type="capsule" size="0.017" fromto="-0.005 0 -0.02 0 0 -0.195" rgba="0.8 0.8 0.82 1"/>
          <body name="FL_calf" pos="0 0 -0.213">
            <joint name="FL_calf_joint" axis="0 1 0" range="-2.818 -0.888" damping="2"/>
            <inertial pos="0.00429862 -0.00097668 -0.14619689" mass="0.195862" fullinertia="0.00148448 0.00149764 0.0000360683 0.000000618827 -0.0000177209 0.00000356626"/>
            <geom name="FL_calf_shank" class="collision" type="capsule" size="0.011" fromto="0.008 0 -0.02 0 0 -0.19" rgba="0.25 0.26 0.29 1"/>
            <geom name="FL_foot" class="foot" type="sphere" size="0.022" pos="0 0 -0.213" rgba="0.08 0.08 0.08 1"/>
            <site name="FL_foot" pos="0 0 -0.213" size="0.03"/>
          </body>
        </body>
      </body>
      <body name="RR_hip" pos="-0.1881 -0.04675 0">
        <joint name="RR_hip_joint" axis="1 0 0" range="-0.863 0.863" damping="1"/>
        <inertial pos="0.0049166 0.00762615 -0.00008865" mass="0.68" fullinertia="0.00039938 0.000733419 0.000468422 -0.0000145901 -0.0000012461 -0.00000157533"/>
        <geom name="RR_hip_motor" class="collision" type="cylinder" size="0.046 0.02" pos="0 -0.045 0" quat="0.7071067811865476 -0.7071067811865476 0 0" rgba="0.35 0.36 0.4 1"/>
        <body name="RR_thigh" pos="0 -0.08 0">
          <joint name="RR_thigh_joint" axis="0 1 0" range="-0.686 4.501" damping="2"/>
          <inertial pos="-0.00304722 0.019315 -0.03050042" mass="1.009" fullinertia="0.0045988 0.00468922 0.000817448 -0.0000613739 -0.000227529 -0.000610808"/>
          <geom name="RR_thigh_shank" class="collision" type="capsule" size="0.017" fromto="-0.005 0 -0.02 0 0 -0.195" rgba="0.8 0.8 0.82 1"/>
          <body name="RR_calf" pos="0 0 -0.213">
            <joint name="RR_calf_joint" axis="0 1 0" range="-2.818 -0.888" damping="2"/>
            <inertial pos="0.00429862 0.00097668 -0.14619689" mass="0.195862" fullinertia="0.00148448 0.00149764 0.0000360683 -0.000000618827 -0.0000177209 -0.00000356626"/>
            <geom name="RR_calf_shank" class="collision" type="capsule" size="0.011" fromto="0.008 0 -0.02 0 0 -0.19" rgba="0.25 0.26 0.29 1"/>
            <geom name="RR_foot" class="foot" type="sphere" size="0.022" pos="0 0 -0.213" rgba="0.08 0.08 0.08 1"/>
            <site name="RR_foot" pos="0 0 -0.213" size="0.03"/>
          </body>
        </body>
      </body>
      <body name="RL_hip" pos="-0.1881 0.04675 0">
        <joint name="RL_hip_joint" axis="1 0 0" range="-0.863 0.863" damping="1"/>
        <inertial pos="0.0049166 -0.00762615 -0.00008865" mass="0.68" fullinertia="0.00039938 0.000733419 0.000468422 0.0000145901 -0.0000012461 0.00000157533"/>
        <geom name="RL_hip_motor" class="collision" type="cylinder" size="0.046 0.02" pos="0 0.045 0" quat="0.7071067811865476 -0.7071067811865476 0 0" rgba="0.35 0.36 0.4 1"/>
        <body name="RL_thigh" pos="0 0.08 0">
          <joint name="RL_thigh_joint" axis="0 1 0" range="-0.686 4.501" damping="2"/>
          <inertial pos="-0.00304722 -0.019315 -0.03050042" mass="1.009" fullinertia="0.0045988 0.00468922 0.000817448 0.0000613739 -0.000227529 0.000610808"/>
          <geom name="RL_thigh_shank" class="collision" type="capsule" size="0.017" fromto="-0.005 0 -0.02 0 0 -0.195" rgba="0.8 0.8 0.82 1"/>
          <body name="RL_calf" pos="0 0 -0.213">
            <joint name="RL_calf_joint" axis="0 1 0" range="-2.818 -0.888" damping="2"/>
            <inertial pos="0.00429862 -0.00097668 -0.14619689" mass="0.195862" fullinertia="0.00148448 0.00149764 0.0000360683 0.000000618827 -0.0000177209 0.00000356626"/>
            <geom name="RL_calf_shank" class="collision" type="capsule" size="0.011" fromto="0.008 0 -0.02 0 0 -0.19" rgba="0.25 0.26 0.29 1"/>
            <geom name="RL_foot" class="foot" type="sphere" size="0.022" pos="0 0 -0.213" rgba="0.08 0.08 0.08 1"/>
            <site name="RL_foot" pos="0 0 -0.213" size="0.03"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor class="go1" name="FR_hip" joint="FR_hip_joint" ctrlrange="-23.7 23.7"/>
    <motor class="go1" name="FR_thigh" joint="FR_thigh_joint" ctrlrange="-23.7 23.7"/>
    <motor class="go1" name="FR_calf" joint="FR_calf_joint" ctrlrange="-35.55 35.55"/>
    <motor class="go1" name="FL_hip" joint="FL_hip_joint" ctrlrange="-23.7 23.7"/>
    <motor class="go1" name="FL_thigh" joint="FL_thigh_joint" ctrlrange="-23.7 23.7"/>
    <motor class="go1" name="FL_calf" joint="FL_calf_joint" ctrlrange="-35.55 35.55"/>
    <motor class="go1" name="RR_hip" joint="RR_hip_joint" ctrlrange="-23.7 23.7"/>
    <motor class="go1" name="RR_thigh" joint="RR_thigh_joint" ctrlrange="-23.7 23.7"/>
    <motor class="go1" name="RR_calf" joint="RR_calf_joint" ctrlrange="-35.55 35.55"/>
    <motor class="go1" name="RL_hip" joint="RL_hip_joint" ctrlrange="-23.7 23.7"/>
    <motor class="go1" name="RL_thigh" joint="RL_thigh_joint" ctrlrange="-23.7 23.7"/>
    <motor class="go1" name="RL_calf" joint="RL_calf_joint" ctrlrange="-35.55 35.55"/>
  </actuator>
  <sensor>
    <framequat name="imu_quat" objtype="site" objname="imu"/>
    <gyro name="imu_gyro" site="imu"/>
    <accelerometer name="imu_acc" site="imu"/>
    <framepos name="base_pos" objtype="site" objname="imu"/>
    <framelinvel name="base_linvel" objtype="site" objname="imu"/>
    <touch name="FR_touch" site="FR_foot"/>
    <touch name="FL_touch" site="FL_foot"/>
    <touch name="RR_touch" site="RR_foot"/>
    <touch name="RL_touch" site="RL_foot"/>
  </sensor>
</mujoco>
