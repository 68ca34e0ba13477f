<?xml version="1.0"?>
<robot name="scara4">
  <!-- written by scarapid: <scarapid_*> elements are ignored by other URDF readers -->
  <scarapid_chain angles="relative" gravity_m_s2="0.0 0.0 -9.81"/>
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0.0 0.0 0.387" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.8325957145940461" upper="1.8325957145940461" effort="0.0" velocity="6.736970912698112"/>
    <dynamics damping="1.0" friction="1.5"/>
    <scarapid_friction stribeck="0.5" stribeck_velocity="0.05"/>
    <scarapid_drive rotor_inertia_kg_m2="0.0001" gear_ratio="100.0" motor_torque_limit_N_m="3.8"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.1625 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="8.0"/>
      <inertia ixx="0.016266666666666665" ixy="0.0" ixz="0.0" iyy="0.07708333333333334" iyz="0.0" izz="0.08001666666666667"/>
    </inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.325 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="0.0" velocity="12.566370614359172"/>
    <dynamics damping="0.5" friction="0.8"/>
    <scarapid_friction stribeck="0.0" stribeck_velocity="0.1"/>
    <scarapid_drive rotor_inertia_kg_m2="6e-05" gear_ratio="80.0" motor_torque_limit_N_m="1.9"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.1375 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="5.0"/>
      <inertia ixx="0.0068333333333333345" ixy="0.0" ixz="0.0" iyy="0.034177083333333344" iyz="0.0" izz="0.03567708333333334"/>
    </inertial>
  </link>
  <joint name="quill" type="prismatic">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.275 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 -1.0"/>
    <limit lower="0.0" upper="0.21" effort="0.0" velocity="1.1"/>
    <dynamics damping="20.0"/>
    <scarapid_drive rotor_inertia_kg_m2="3e-05" gear_ratio="314.1592653589793" motor_torque_limit_N_m="1.3"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.0 0.0 -0.1" rpy="0.0 0.0 0.0"/>
      <mass value="1.2"/>
      <inertia ixx="0.012296874999999999" ixy="0.0" ixz="0.0" iyy="0.012296874999999999" iyz="0.0" izz="9.375e-05"/>
    </inertial>
  </link>
  <joint name="wrist" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.0 0.0 -0.25" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="0.0" velocity="20.943951023931955"/>
    <dynamics damping="0.05"/>
    <scarapid_drive rotor_inertia_kg_m2="3e-05" gear_ratio="30.0"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0.0 0.0 -0.01" rpy="0.0 0.0 0.0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0001733333333333333" ixy="0.0" ixz="0.0" iyy="0.0001733333333333333" iyz="0.0" izz="0.00032"/>
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link4"/>
    <child link="tool"/>
    <origin xyz="0.0 0.0 -0.03" rpy="0.0 0.0 0.0"/>
  </joint>
  <link name="tool"/>
</robot>
