<?xml version="1.0"?>
<!--
  The quadrotor with its 2-link arm, for viewers (RViz RobotModel, Foxglove): what the visualizer
  publishes on robot_description; it moves the frames on /tf (world -> base_link -> link1 -> link2 -> gripper).
  Frames and geometry: docs/MODEL.md section 2. Dimensions, masses and inertias are those of
  quadmanip_sim/config/plant.yaml; tests/unit/bringup/test_urdf.py checks every one against
  load_plant_params(), and the display-only sizes (hub, bars, rotor discs, gripper, joint spheres)
  against quadmanip_bringup.markers. Change plant.yaml and this file together.
  - base_link: body center, body axes (x towards rotor 1). Rotors 1 and 3 on body x (+d, -d), 2 and 4
    on body y (-d, +d), d = arm_length 0.24 m; the massless base link L0 = 0.05 m hangs from the center.
    Inertial: the quadrotor's mass m (rotors and base link included) and body inertia.
  - joint1: about body x at (0, 0, -L0) of base_link; link1 hangs along its -z (L1 = 0.15 m).
  - joint2: about link-1 y at (0, 0, -L1) of link1; link2 hangs along its -z (L2 = 0.15 m).
  - gripper: fixed at (0, 0, -L2) of link2.
  Links are uniform solid rods of radius 0.01 m, mass 0.10 kg: about their center
  ixx = iyy = m (3 r^2 + L^2) / 12 = 1.9e-4 kg m^2, izz = m r^2 / 2 = 5e-6 kg m^2.
  Joint limits: effort = the plant's torque limit (10 N m); the plant has no position or speed limit,
  so the position range is [-pi, pi] (the operating region's) and the velocity limit a nominal 100 rad/s.
-->
<robot name="quadmanip">
  <material name="dark"><color rgba="0.20 0.20 0.25 1.0"/></material>
  <material name="grey"><color rgba="0.55 0.55 0.60 1.0"/></material>
  <material name="light"><color rgba="0.85 0.85 0.85 1.0"/></material>
  <material name="spin_positive"><color rgba="0.20 0.80 1.00 0.55"/></material>
  <material name="spin_negative"><color rgba="1.00 0.30 0.90 0.55"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="8.1e-3" ixy="0" ixz="0" iyy="8.1e-3" iyz="0" izz="14.2e-3"/>
    </inertial>
    <visual name="hub">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.10 0.10 0.04"/></geometry>
      <material name="dark"/>
    </visual>
    <visual name="bar_x">
      <!-- rotors 1 - 3: a cylinder along body x (its z turned onto x) -->
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.008" length="0.48"/></geometry>
      <material name="grey"/>
    </visual>
    <visual name="bar_y">
      <!-- rotors 2 - 4: a cylinder along body y -->
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.008" length="0.48"/></geometry>
      <material name="grey"/>
    </visual>
    <visual name="rotor1">
      <origin xyz="0.24 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.10" length="0.005"/></geometry>
      <material name="spin_positive"/>
    </visual>
    <visual name="rotor2">
      <origin xyz="0 -0.24 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.10" length="0.005"/></geometry>
      <material name="spin_negative"/>
    </visual>
    <visual name="rotor3">
      <origin xyz="-0.24 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.10" length="0.005"/></geometry>
      <material name="spin_positive"/>
    </visual>
    <visual name="rotor4">
      <origin xyz="0 0.24 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.10" length="0.005"/></geometry>
      <material name="spin_negative"/>
    </visual>
    <visual name="base_link_rod">
      <!-- the massless base link L0, center to joint 1 -->
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.05"/></geometry>
      <material name="grey"/>
    </visual>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="10.0" velocity="100.0"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <mass value="0.10"/>
      <inertia ixx="1.9e-4" ixy="0" ixz="0" iyy="1.9e-4" iyz="0" izz="5.0e-6"/>
    </inertial>
    <visual name="rod">
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.15"/></geometry>
      <material name="light"/>
    </visual>
    <visual name="joint_sphere">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="dark"/>
    </visual>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 -0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="10.0" velocity="100.0"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <mass value="0.10"/>
      <inertia ixx="1.9e-4" ixy="0" ixz="0" iyy="1.9e-4" iyz="0" izz="5.0e-6"/>
    </inertial>
    <visual name="rod">
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.15"/></geometry>
      <material name="light"/>
    </visual>
    <visual name="joint_sphere">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="dark"/>
    </visual>
  </link>

  <joint name="gripper_joint" type="fixed">
    <parent link="link2"/>
    <child link="gripper"/>
    <origin xyz="0 0 -0.15" rpy="0 0 0"/>
  </joint>

  <link name="gripper">
    <visual name="gripper">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.008"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
</robot>
