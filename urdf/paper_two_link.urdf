<?xml version="1.0"?>
<!--
  The planar two-link arm of the paper's Sec. VI (see shared BENCHMARK.md, "Arm"):
  l1 = l2 = 4.5 m, m1 = m2 = 1.5075 kg, each link a uniform slender rod with its centre
  of mass at l/2 and I_zz = I_yy = m l^2 / 12 = 2.54390625 kg m^2 about the centre of mass
  (I_xx = 0 about the rod's own axis). Revolute joints about z; the end-effector frame
  sits at the tip of link 2. Link-side data only: the rotor inertias J_m live in the
  motor layer, not in these link inertias.
-->
<robot name="paper_two_link">
  <link name="base_link"/>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="1000" velocity="100"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="2.25 0 0" rpy="0 0 0"/>
      <mass value="1.5075"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="2.54390625" iyz="0" izz="2.54390625"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="4.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="1000" velocity="100"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="2.25 0 0" rpy="0 0 0"/>
      <mass value="1.5075"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="2.54390625" iyz="0" izz="2.54390625"/>
    </inertial>
  </link>
  <joint name="end_effector_joint" type="fixed">
    <parent link="link2"/>
    <child link="end_effector"/>
    <origin xyz="4.5 0 0" rpy="0 0 0"/>
  </joint>
  <link name="end_effector"/>
</robot>
