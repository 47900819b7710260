<?xml version="1.0"?>
<!-- A differential-drive cart: a box on two coaxial wheels (r = 0.1 m, track 0.4 m), axles along y. -->
<robot name="cart">
  <link name="base">
    <inertial><origin xyz="0 0 0.1"/><mass value="4.0"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.08"/></inertial>
    <visual><origin xyz="0 0 0.1"/><geometry><box size="0.3 0.3 0.1"/></geometry></visual>
  </link>
  <link name="left_wheel">
    <inertial><mass value="0.5"/><inertia ixx="0.0013" ixy="0" ixz="0" iyy="0.0013" iyz="0" izz="0.0025"/></inertial>
    <collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1" length="0.02"/></geometry></collision>
  </link>
  <link name="right_wheel">
    <inertial><mass value="0.5"/><inertia ixx="0.0013" ixy="0" ixz="0" iyy="0.0013" iyz="0" izz="0.0025"/></inertial>
    <collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1" length="0.02"/></geometry></collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base"/><child link="left_wheel"/><origin xyz="0 0.2 0.1"/><axis xyz="0 1 0"/>
  </joint>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base"/><child link="right_wheel"/><origin xyz="0 -0.2 0.1"/><axis xyz="0 1 0"/>
  </joint>
</robot>
