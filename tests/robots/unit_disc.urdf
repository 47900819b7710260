<?xml version="1.0"?>
<!-- A thin uniform disc, the only link: m = 1 kg, r = 1 m, thickness 1 mm.
     Its inertia is that of a thin disc (m r^2 / 4 diametral, m r^2 / 2 axial),
     the thickness not counted, as in sympy's rolling disc. -->
<robot name="unit_disc">
  <link name="disc">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.25" ixy="0" ixz="0" iyy="0.25" iyz="0" izz="0.5"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="1.0" length="0.001"/>
      </geometry>
    </collision>
  </link>
</robot>
