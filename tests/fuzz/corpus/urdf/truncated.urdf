<?xml version="1.0"?>
<!--
  One safecell worker: a 2-DOF holonomic base (prismatic x, y in the world
  frame) carrying a Comau Smart5 SiX arm, a flange and a tool (gripper TCP).

  Arm kinematics from the public standard-DH data of the Smart5 SiX
  (metres, radians; theta_i = q_i + offset_i):
      a     = [0.150, 0.590, 0.130, 0,      0,     0    ]
      d     = [0.450, 0,     0,     0.6471, 0,     0.095]
      alpha = [-pi/2, 0,     -pi/2, pi/2,   -pi/2, 0    ]
      off   = [0,     -pi/2, -pi/2, 0,      0,     0    ]
  DH link i is T = Rz(q_i + off_i) Tz(d_i) Tx(a_i) Rx(alpha_i). In URDF the
  rotation Rz(q_i) is the joint's motion about its z axis, and the constant
  part Rz(off_i) Tz(d_i) Tx(a_i) Rx(alpha_i) is the origin of the next joint:
      xyz = (a_i cos off_i, a_i sin off_i, d_i), rpy = (alpha_i, 0, off_i).

  Mounting: the DH base frame (arm_base) sits 0.50 m above the floor, on the
  top plate of the mobile base, axes aligned with the world.
  Base joints: x in [-8, 8] m, y in [-6, 6] m, 1.0 m/s each (a typical
  omnidirectional AGV speed in a shared cell).
  Arm joint limits (deg): +-170, -85/+155, -170/0, +-210, +-130, +-2700;
  speeds (deg/s): 140, 160, 170, 450, 375, 550. Wrist-centre reach 1.40 m.
  Tool: the TCP is 0.150 m along the flange z axis; the tool frame is the
  flange frame turned by pi about x, so that with the flange pointing down
  (grasping the load from above) the tool frame is aligned with the world
  and its ZYX Euler angles are near (yaw, 0, 0), far from the chart's
  singularity at pitch = +-pi/2.

  Visual and collision geometry: the project's meshes (tools/generate_meshes.cc
  writes assets/meshes/), one binary glTF (.glb) per link in the link's own frame, made of
  closed convex parts (the collision world builds one hull per part). Mesh
  paths are relative to this file; package://NAME/... is also accepted and
  resolves against the nearest folder named NAME above this file.
-->
<robot name="smart5six_worker">
  <material name="comau_white"><color rgba="0.92 0.92 0.90 1"/></material>
  <material name="agv_grey"><color rgba="0.35 0.37 0.40 1"/></material>
  <material name="steel"><color rgba="0.60 0.60 0.62 1"/></material>
  <material name="gripper_black"><color rgba="0.20 0.20 0.22 1"/></material>
  <link name="world"/>

  <joint name="base_x" type="prismatic">
    <parent link="world"/>
    <child link="base_x_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-8.0" upper="8.0" velocity="1.0" effort="2000"/>
  </joint>
  <link name="base_x_link"/>

  <joint name="base_y" type="prismatic">
    <parent link="base_x_link"/>
    <child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.0" upper="6.0" velocity="1.0" effort="2000"/>
  </joint>
  <!-- The mobile base: its frame is on the floor under the arm's axis 1. -->
  <link name="base_link">
    <visual>
      <geometry><mesh filename="../meshes/worker/base_link.glb"/></geometry>
      <material name="agv_grey"/>
    </visual>
    <collision>
      <geometry><mesh filename="../meshes/worker/base_link.glb"/></geometry>
    </collision>
  </link>

  <joint name="arm_mount" type="fixed">
    <parent link="base_link"/>
    <child link="arm_base"/>
    <origin xyz="0 0 0.50" rpy="0 0 0"/>
  </joint>
  <!-- DH frame 0 of the arm: base/column. -->
  <link name="arm_base">
    <visual>
      <geometry><mesh filename="../meshes/worker/arm_base.glb"/></geometry>
      <material name="comau_white"/>
    </visual>
    <collision>
      <geometry><mesh filename="../meshes/worker/arm_base.glb"/></geometry>
    </collision>
  </link>

  <joint name="joint_1" type="revolute">
    <parent link="arm_base"/>
    <child link="shoulder"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" velocity="2.44