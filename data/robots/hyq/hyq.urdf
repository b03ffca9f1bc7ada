<?xml version="1.0"?>
<!-- gaitlab built-in HyQ, written by scripts/make_hyq_urdf.py (do not edit by hand).
     Parameters of the IIT DLS hyq-description model (Apache-2.0): total 84.756 kg. -->
<robot name="hyq">
  <link name="trunk">
    <inertial>
      <origin xyz="0.01 0.0 0.00358"/>
      <mass value="58.96"/>
      <inertia ixx="1.5725937" iyy="8.5015928" izz="9.1954911" ixy="0.028375" ixz="-0.203139" iyz="-0.004462"/>
    </inertial>
  </link>
  <!-- LF leg -->
  <joint name="lf_haa_joint" type="revolute">
    <origin xyz="0.3735 0.207 0" rpy="0 1.570796326795 3.14159265359"/>
    <parent link="trunk"/>
    <child link="lf_hipassembly"/>
    <axis xyz="0 0 1"/>
    <limit effort="150.0" velocity="12.0" lower="-1.221730476396" upper="0.436332312999"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="lf_hipassembly">
    <inertial>
      <origin xyz="0.04263 0.0 0.16931"/>
      <mass value="2.93"/>
      <inertia ixx="0.05071" iyy="0.05486" izz="0.00571" ixy="-4e-05" ixz="-0.00159" iyz="-5e-05"/>
    </inertial>
  </link>
  <joint name="lf_hfe_joint" type="revolute">
    <origin xyz="0.08 0 0" rpy="1.570796326795 0 0"/>
    <parent link="lf_hipassembly"/>
    <child link="lf_upperleg"/>
    <axis xyz="0 0 1"/>
    <limit effort="150.0" velocity="12.0" lower="-0.872664625997" upper="1.221730476396"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="lf_upperleg">
    <inertial>
      <origin xyz="0.15074 -0.02625 0.0"/>
      <mass value="2.638"/>
      <inertia ixx="0.00368" iyy="0.02719" izz="0.02811" ixy="-0.00302" ixz="0.0001" iyz="2e-05"/>
    </inertial>
  </link>
  <joint name="lf_kfe_joint" type="revolute">
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <parent link="lf_upperleg"/>
    <child link="lf_lowerleg"/>
    <axis xyz="0 0 1"/>
    <limit effort="150.0" velocity="12.0" lower="-2.443460952792" upper="-0.349065850399"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="lf_lowerleg">
    <inertial>
      <origin xyz="0.1254 4e-05 -0.0001"/>
      <mass value="0.881"/>
      <inertia ixx="0.00047" iyy="0.01256" izz="0.01233" ixy="6e-05" ixz="-1e-05" iyz="0.0"/>
    </inertial>
  </link>
  <joint name="lf_foot_joint" type="fixed">
    <origin xyz="0.341 0 0" rpy="1.570796326795 0 -1.570796326795"/>
    <parent link="lf_lowerleg"/>
    <child link="lf_foot"/>
  </joint>
  <link name="lf_foot">
    <collision>
      <geometry><sphere radius="0.02175"/></geometry>
    </collision>
  </link>
  <!-- RF leg -->
  <joint name="rf_haa_joint" type="revolute">
    <origin xyz="0.3735 -0.207 0" rpy="0 1.570796326795 0"/>
    <parent link="trunk"/>
    <child link="rf_hipassembly"/>
    <axis xyz="0 0 1"/>
    <limit effort="150.0" velocity="12.0" lower="-1.221730476396" upper="0.436332312999"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="rf_hipassembly">
    <inertial>
      <origin xyz="0.04263 0.0 -0.16931"/>
      <mass value="2.93"/>
      <inertia ixx="0.05071" iyy="0.05486" izz="0.00571" ixy="4e-05" ixz="0.00159" iyz="-5e-05"/>
    </inertial>
  </link>
  <joint name="rf_hfe_joint" type="revolute">
    <origin xyz="0.08 0 0" rpy="-1.570796326795 0 0"/>
    <parent link="rf_hipassembly"/>
    <child link="rf_upperleg"/>
    <axis xyz="0 0 1"/>
    <limit effort="150.0" velocity="12.0" lower="-0.872664625997" upper="1.221730476396"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="rf_upperleg">
    <inertial>
      <origin xyz="0.15074 -0.02625 0.0"/>
      <mass value="2.638"/>
      <inertia ixx="0.00368" iyy="0.02719" izz="0.02811" ixy="-0.00302" ixz="0.0001" iyz="2e-05"/>
    </inertial>
  </link>
  <joint name="rf_kfe_joint" type="revolute">
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <parent link="rf_upperleg"/>
    <child link="rf_lowerleg"/>
    <axis xyz="0 0 1"/>
    <limit effort="150.0" velocity="12.0" lower="-2.443460952792" upper="-0.349065850399"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="rf_lowerleg">
    <inertial>
      <origin xyz="0.1254 4e-05 -0.0001"/>
      <mass value="0.881"/>
      <inertia ixx="0.00047" iyy="0.01256" izz="0.01233" ixy="6e-05" ixz="-1e-05" iyz="0.0"/>
    </inertial>
  </link>
  <joint name="rf_foot_joint" type="fixed">
    <origin xyz="0.341 0 0" rpy="1.570796326795 0 -1.570796326795"/>
    <parent link="rf_lowerleg"/>
    <child link="rf_foot"/>
  </joint>
  <link name="rf_foot">
    <collision>
      <geometry><sphere radius="0.02175"/></geometry>
    </collision>
  </link>
  <!-- LH leg -->
  <joint name="lh_haa_joint" type="revolute">
    <origin xyz="-0.3735 0.207 0" rpy="0 1.570796326795 3.14159265359"/>
    <parent link="trunk"/>
    <child link="lh_hipassembly"/>
    <axis xyz="0 0 1"/>
    <limit effort="150.0" velocity="12.0" lower="-1.221730476396" upper="0.436332312999"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="lh_hipassembly">
    <inertial>
      <origin xyz="0.04263 0.0 -0.16931"/>
      <mass value="2.93"/>
      <inertia ixx="0.05071" iyy="0.05486" izz="0.00571" ixy="4e-05" ixz="0.00159" iyz="-5e-05"/>
    </inertial>
  </link>
  <joint name="lh_hfe_joint" type="revolute">
    <origin xyz="0.08 0 0" rpy="1.570796326795 0 0"/>
    <parent link="lh_hipassembly"/>
    <child link="lh_upperleg"/>
    <axis xyz="0 0 1"/>
    <limit effort="150.0" velocity="12.0" lower="-1.221730476396" upper="0.872664625997"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="lh_upperleg">
    <inertial>
      <origin xyz="0.15074 0.02625 0.0"/>
      <mass value="2.638"/>
      <inertia ixx="0.00368" iyy="0.02719" izz="0.02811" ixy="0.00302" ixz="-0.0001" iyz="2e-05"/>
    </inertial>
  </link>
  <joint name="lh_kfe_joint" type="revolute">
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <parent link="lh_upperleg"/>
    <child link="lh_lowerleg"/>
    <axis xyz="0 0 1"/>
    <limit effort="150.0" velocity="12.0" lower="0.349065850399" upper="2.443460952792"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="lh_lowerleg">
    <inertial>
      <origin xyz="0.1254 -4e-05 0.0001"/>
      <mass value="0.881"/>
      <inertia ixx="0.00047" iyy="0.01256" izz="0.01233" ixy="-6e-05" ixz="1e-05" iyz="0.0"/>
    </inertial>
  </link>
  <joint name="lh_foot_joint" type="fixed">
    <origin xyz="0.341 0 0" rpy="1.570796326795 0 -1.570796326795"/>
    <parent link="lh_lowerleg"/>
    <child link="lh_foot"/>
  </joint>
  <link name="lh_foot">
    <collision>
      <geometry><sphere radius="0.02175"/></geometry>
    </collision>
  </link>
  <!-- RH leg -->
  <joint name="rh_haa_joint" type="revolute">
    <origin xyz="-0.3735 -0.207 0" rpy="0 1.570796326795 0"/>
    <parent link="trunk"/>
    <child link="rh_hipassembly"/>
    <axis xyz="0 0 1"/>
    <limit effort="150.0" velocity="12.0" lower="-1.221730476396" upper="0.436332312999"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="rh_hipassembly">
    <inertial>
      <origin xyz="0.04263 0.0 0.16931"/>
      <mass value="2.93"/>
      <inertia ixx="0.05071" iyy="0.05486" izz="0.00571" ixy="-4e-05" ixz="-0.00159" iyz="-5e-05"/>
    </inertial>
  </link>
  <joint name="rh_hfe_joint" type="revolute">
    <origin xyz="0.08 0 0" rpy="-1.570796326795 0 0"/>
    <parent link="rh_hipassembly"/>
    <child link="rh_upperleg"/>
    <axis xyz="0 0 1"/>
    <limit effort="150.0" velocity="12.0" lower="-1.221730476396" upper="0.872664625997"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="rh_upperleg">
    <inertial>
      <origin xyz="0.15074 0.02625 0.0"/>
      <mass value="2.638"/>
      <inertia ixx="0.00368" iyy="0.02719" izz="0.02811" ixy="0.00302" ixz="-0.0001" iyz="2e-05"/>
    </inertial>
  </link>
  <joint name="rh_kfe_joint" type="revolute">
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <parent link="rh_upperleg"/>
    <child link="rh_lowerleg"/>
    <axis xyz="0 0 1"/>
    <limit effort="150.0" velocity="12.0" lower="0.349065850399" upper="2.443460952792"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="rh_lowerleg">
    <inertial>
      <origin xyz="0.1254 -4e-05 0.0001"/>
      <mass value="0.881"/>
      <inertia ixx="0.00047" iyy="0.01256" izz="0.01233" ixy="-6e-05" ixz="1e-05" iyz="0.0"/>
    </inertial>
  </link>
  <joint name="rh_foot_joint" type="fixed">
    <origin xyz="0.341 0 0" rpy="1.570796326795 0 -1.570796326795"/>
    <parent link="rh_lowerleg"/>
    <child link="rh_foot"/>
  </joint>
  <link name="rh_foot">
    <collision>
      <geometry><sphere radius="0.02175"/></geometry>
    </collision>
  </link>
  <gaitlab>
    <home joint="lf_haa_joint" position="-0.2"/>
    <home joint="lf_hfe_joint" position="0.75"/>
    <home joint="lf_kfe_joint" position="-1.5"/>
    <home joint="rf_haa_joint" position="-0.2"/>
    <home joint="rf_hfe_joint" position="0.75"/>
    <home joint="rf_kfe_joint" position="-1.5"/>
    <home joint="lh_haa_joint" position="-0.2"/>
    <home joint="lh_hfe_joint" position="-0.75"/>
    <home joint="lh_kfe_joint" position="1.5"/>
    <home joint="rh_haa_joint" position="-0.2"/>
    <home joint="rh_hfe_joint" position="-0.75"/>
    <home joint="rh_kfe_joint" position="1.5"/>
  </gaitlab>
</robot>
