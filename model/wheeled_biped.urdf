<?xml version="1.0"?>
<!--
  The wheeled-foot biped of model/wheeled_biped.toml as a URDF, written by hand from its
  values (keep the two in step: tests/urdf_import.rs imports this file and requires the
  same normal form as the TOML). Sagittal plane x-z, z up; every joint turns about -y,
  which is counter-clockwise seen with x to the right and z up, as the model's angles are.
  The axle is the root; th0 is the base angle (prescribed on import), th1..th3 the joints.
  Links are boxes along their own z axis so that viewers show them.

  Import it as the README shows (plane xz, th0 prescribed, field base).
-->
<robot name="wheeled_biped">
  <link name="axle"/>
  <link name="base"/>

  <link name="shank">
    <inertial>
      <origin xyz="0 0 0.07"/>
      <mass value="0.35"/>
      <inertia ixx="0.0018" ixy="0" ixz="0" iyy="0.0018" iyz="0" izz="0.0018"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.075"/>
      <geometry><box size="0.03 0.03 0.15"/></geometry>
    </visual>
  </link>

  <link name="thigh">
    <inertial>
      <origin xyz="0 0 0.065"/>
      <mass value="0.45"/>
      <inertia ixx="0.0026" ixy="0" ixz="0" iyy="0.0026" iyz="0" izz="0.0026"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.075"/>
      <geometry><box size="0.03 0.03 0.15"/></geometry>
    </visual>
  </link>

  <link name="body">
    <inertial>
      <origin xyz="0 0 0.12"/>
      <mass value="3.2"/>
      <inertia ixx="0.021" ixy="0" ixz="0" iyy="0.021" iyz="0" izz="0.021"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.12"/>
      <geometry><box size="0.1 0.2 0.24"/></geometry>
    </visual>
  </link>

  <joint name="th0" type="revolute">
    <parent link="axle"/>
    <child link="base"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="0" velocity="100"/>
  </joint>

  <joint name="th1" type="revolute">
    <parent link="base"/>
    <child link="shank"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="20" velocity="30"/>
  </joint>

  <joint name="th2" type="revolute">
    <parent link="shank"/>
    <child link="thigh"/>
    <origin xyz="0 0 0.15"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="20" velocity="30"/>
  </joint>

  <joint name="th3" type="revolute">
    <parent link="thigh"/>
    <child link="body"/>
    <origin xyz="0 0 0.15"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="20" velocity="30"/>
  </joint>
</robot>
