<?xml version="1.0"?>
<!-- A Crazyflie 2.x "X" stand-in after gym-pybullet-drones' cf2x.urdf: one rigid body with the
     Crazyflie's mass and inertia. The four rotor forces are applied by dtp_course/envs/drone.py
     at the arm tips (arm 0.0397 m), so no propeller links are needed. -->
<robot name="cf2x">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.027"/>
      <inertia ixx="1.4e-5" ixy="0.0" ixz="0.0" iyy="1.4e-5" iyz="0.0" izz="2.17e-5"/>
    </inertial>
    <visual>
      <geometry><cylinder radius="0.06" length="0.025"/></geometry>
    </visual>
    <collision>
      <geometry><cylinder radius="0.06" length="0.025"/></geometry>
    </collision>
  </link>
</robot>
